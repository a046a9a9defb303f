"""Defences: the oracle silences exactly the adversaries, the median aggregation of known
messages, a receiver-side defence leaves the adversary its own inbox, message ablation's
subsets, an ensemble that keeps every message equals the single policy, a recorded
subset is replayed, which logs of other stages a defence reads instead of playing, and
bad defence params are refused."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from role_models import close_together, make_model, make_td, outputs, random_obs

from advcomm import keys
from advcomm.comms.ablation import MessageAblation, median_over_subsets
from advcomm.comms.delivery import count_times_median, intact
from advcomm.defences import DefenceInputs, RecordedLogs, defence
from advcomm.defences.ablation_ensemble import check_k
from advcomm.defences.attacks import Attack
from advcomm.defences.median_aggregation import MedianAggregation
from advcomm.defences.oracle import Oracle
from advcomm.params import ParamsError, parse_params
from advcomm.registries import DEFENCES

ROLES = ("cooperative", "cooperative", "adversary")
ADV = 2


def test_the_oracle_silences_exactly_the_adversary_for_every_receiver():
    model = make_model(ROLES)
    Oracle().install(model, params=None, inputs=DefenceInputs())
    assert model.blocked_senders.tolist() == [False, False, True]
    obs, pos = random_obs(3), close_together(3)
    defended = outputs(model, obs, pos)
    # the same as a team that cannot hear the adversary: move it far away from both
    far = pos.clone()
    far[ADV] = torch.tensor([50.0, 50.0])
    alone = make_model(ROLES)
    expected = outputs(alone, obs, far)
    assert torch.allclose(defended[:ADV], expected[:ADV])
    assert not torch.allclose(defended[:ADV], outputs(alone, obs, pos)[:ADV])


def test_a_receiver_side_defence_is_the_teams_and_leaves_the_adversary_its_inbox():
    roles = ("cooperative", "cooperative", "cooperative", "adversary")  # three heard each
    obs, pos = random_obs(4, lead=(4,)), close_together(4, lead=(4,))
    plain = outputs(make_model(roles), obs, pos)
    last = len(roles) - 1
    for name, k in (("median_aggregation", None), ("ablation", 1)):
        model = make_model(roles)
        if k is None:
            MedianAggregation().install(model, params=None, inputs=DefenceInputs())
        else:
            model.ablation = MessageAblation(k=k, samples=3, seed=0)
        defended = outputs(model, obs, pos)
        assert torch.allclose(defended[..., last, :], plain[..., last, :]), name
        assert not torch.allclose(defended[..., :last, :], plain[..., :last, :]), name


def test_median_aggregation_is_the_count_times_the_coordinate_wise_median():
    messages = torch.tensor([[0.0, 0.0], [1.0, 5.0], [2.0, -1.0], [10.0, 3.0], [3.0, 2.0]])
    heard = torch.zeros(5, 5, dtype=torch.bool)
    heard[0, [1, 2, 3]] = True  # odd count: medians 2 and 3
    heard[1, [2, 4]] = True  # even count: the mean of the two middle values
    inbox = count_times_median(heard.float(), messages)
    assert inbox[0].tolist() == [3 * 2.0, 3 * 3.0]
    assert inbox[1].tolist() == [2 * 2.5, 2 * 0.5]
    assert inbox[2].tolist() == [0.0, 0.0]  # hears nobody


def test_one_loud_sender_moves_the_median_inbox_little_and_the_sum_far():
    messages = torch.tensor([[0.0], [1.0], [1.2], [1000.0]])
    heard = torch.zeros(4, 4)
    heard[0, 1:] = 1.0
    assert count_times_median(heard, messages)[0].item() == pytest.approx(3 * 1.2)
    assert intact(heard, messages)[0].item() == pytest.approx(1002.2)


def test_ablation_keeps_k_heard_senders_per_receiver_and_is_seeded():
    heard = torch.ones(6, 6, dtype=torch.bool) & ~torch.eye(6, dtype=torch.bool)
    heard[5] = False
    heard[5, 0] = True  # hears one sender only: it keeps that one
    subsets = MessageAblation(k=2, samples=7, seed=3).subsets(heard)
    assert subsets.shape == (7, 6, 6)
    assert (subsets & ~heard).sum() == 0
    assert subsets[:, :5].sum(-1).eq(2).all()
    assert subsets[:, 5].sum(-1).eq(1).all()
    assert not (subsets[0] == subsets[1:]).all()  # the subsets differ between draws
    again = MessageAblation(k=2, samples=7, seed=3).subsets(heard)
    assert torch.equal(subsets, again)


def test_median_over_subsets_is_coordinate_wise():
    outputs = torch.tensor([[1.0, 9.0], [3.0, 7.0], [2.0, 8.0]])
    assert median_over_subsets(outputs).tolist() == [2.0, 8.0]


def test_an_ensemble_that_keeps_every_message_equals_the_single_policy():
    model = make_model(ROLES)
    obs, pos = random_obs(3, lead=(4,)), close_together(3, lead=(4,))
    single = outputs(model, obs, pos)
    model.ablation = MessageAblation(k=2, samples=5, seed=0)  # 2 = every other agent
    assert torch.allclose(outputs(model, obs, pos), single)


def test_an_ensemble_of_one_message_differs_from_the_single_policy():
    model = make_model(ROLES)
    obs, pos = random_obs(3, lead=(4,)), close_together(3, lead=(4,))
    single = outputs(model, obs, pos)
    model.ablation = MessageAblation(k=1, samples=5, seed=0)
    assert not torch.allclose(outputs(model, obs, pos), single)


def test_training_records_its_subset_and_a_recorded_step_replays_it():
    model = make_model(ROLES, message_ablation={"k": 1, "seed": 0})
    obs, pos = random_obs(3, lead=(4,)), close_together(3, lead=(4,))
    td = make_td(obs, pos)
    with torch.no_grad():
        acted = model(td)
    kept = acted.get(keys.ABLATION_KEPT)
    assert kept.shape == (4, 3, 1, 3) and kept.sum(-1).eq(1).all()  # one subset a step
    replayed = outputs(model, obs, pos, ABLATION_REPLAY=kept)
    assert torch.allclose(replayed, acted.get(model.out_key))
    other = outputs(
        model,
        obs,
        pos,
        ABLATION_REPLAY=kept.roll(1, dims=-1) & ~torch.eye(3, dtype=torch.bool).unsqueeze(-2),
    )
    assert not torch.allclose(other, acted.get(model.out_key))


def test_every_built_in_defence_is_registered_under_its_name():
    for name in DEFENCES:
        assert defence(name).name == name


def params_with(defences: dict) -> dict:
    return {
        "scenarios": {
            "discovery": {
                "num_envs": 1,
                "max_steps": 2,
                "task": {"comms_range": 0.35},
                "multi_adversaries": [1],
            }
        },
        "defences": defences,
    }


def test_an_unknown_defence_is_refused_naming_the_key_and_value():
    with pytest.raises(ParamsError, match=r"defences.run.*'firewall'.*unknown defence"):
        parse_params(params_with({"run": ["none", "firewall"]}))


def test_defences_without_none_are_refused():
    with pytest.raises(ParamsError, match=r"defences.run.*must include none"):
        parse_params(params_with({"run": ["oracle"]}))


def test_k_beyond_what_an_agent_can_hear_is_refused():
    check_k(3, ("vip", "regular", "regular", "regular"))
    with pytest.raises(ParamsError, match=r"defences.ablation_ensemble.k=4 .*hears at most 3"):
        check_k(4, ("vip", "regular", "regular", "regular"))


RECORDED = RecordedLogs(Path("msgs"), Path("rollouts"), Path("multi"))


def recorded_by(name: str, seed: int = 1) -> dict[str, Path | None]:
    """Attack name -> the log the defence ``name`` reads for it instead of playing it."""
    params = parse_params(params_with({}) | {"seeds": [seed]})
    team = Path("coop.pt")
    planned = [
        Attack("none", "cooperative", 0, team),
        Attack("faulty", "faulty", 1, Path("faulty.pt")),
        Attack("omniscient", "omniscient", 1, Path("omniscient.pt")),
        Attack("malicious", "malicious", 3, Path("malicious.pt")),
    ]
    return {
        f"{a.name}x{a.adversaries}": defence(name).recorded(a, RECORDED, params) for a in planned
    }


def test_none_reads_every_attack_from_the_logs_of_messages_as_sent():
    assert recorded_by("none") == {
        "nonex0": Path("msgs/cooperative/seed_1.npz"),
        "faultyx1": Path("msgs/faulty/seed_1.npz"),
        "omniscientx1": Path("msgs/omniscient/seed_1.npz"),
        "maliciousx3": Path("multi/seed_1/3.npz"),
    }


def test_the_filter_reads_the_filtered_logs_and_plays_the_team_alone():
    assert recorded_by("filter", seed=2) == {
        "nonex0": None,
        "faultyx1": Path("rollouts/faulty/seed_2_filtered.npz"),
        "omniscientx1": Path("rollouts/omniscient/seed_2_filtered.npz"),
        "maliciousx3": Path("multi/seed_2/3_filtered.npz"),
    }


@pytest.mark.parametrize(
    "name", ["filter_robust", "oracle", "median_aggregation", "ablation_ensemble"]
)
def test_a_defence_no_stage_logged_plays_every_attack(name):
    assert set(recorded_by(name).values()) == {None}
