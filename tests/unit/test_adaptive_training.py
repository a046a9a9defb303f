"""Adaptive attackers meet each defence in training as it is deployed: the policy built
from a defence's ``in_training`` declaration gives the team the inbox and actions the
deployed defence gives it, on a hand-built batch, and PPO's replay of a collected step
gives the same again; defences that cannot be trained against are refused, and an
attacker's policy trained against another defence (or another ``k``) is refused where it
is loaded."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from role_models import close_together, make_model, make_td, outputs, random_obs

from advcomm import keys
from advcomm.adaptive import adaptive_attack, adaptive_attacks, trained_adaptive
from advcomm.defences import DefenceInputs, defence
from advcomm.defences.attacks import attacks, check_adaptive
from advcomm.detection import make_detector
from advcomm.params import ParamsError, parse_params
from advcomm.training.policy_file import PolicyFileError, save_policy

ROOT = Path(__file__).resolve().parents[2]
ROLES = ("cooperative", "cooperative", "cooperative", "adversary")  # each hears three
TEAM = slice(0, 3)


def params(**defences):
    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    raw["defences"].update(defences)
    return parse_params(raw).for_seed(0)


def inputs() -> tuple[torch.Tensor, torch.Tensor]:
    return random_obs(len(ROLES), lead=(6,)), close_together(len(ROLES), lead=(6,))


def test_median_aggregation_in_training_gives_the_team_the_deployed_inbox():
    p = params()
    declared = defence("median_aggregation").in_training(p, DefenceInputs())
    trained = make_model(ROLES, team_delivery=declared.team_delivery)
    deployed = make_model(ROLES)
    defence("median_aggregation").install(deployed, p, DefenceInputs())
    obs, pos = inputs()
    plain = outputs(make_model(ROLES), obs, pos)
    assert torch.allclose(outputs(trained, obs, pos), outputs(deployed, obs, pos))
    assert not torch.allclose(outputs(trained, obs, pos)[..., TEAM, :], plain[..., TEAM, :])
    # the adversary keeps the plain sum of what it hears
    assert torch.allclose(outputs(trained, obs, pos)[..., 3, :], plain[..., 3, :])


def test_the_ensemble_in_training_acts_as_deployed_and_replays_its_subsets(tmp_path):
    p = params(ablation_ensemble={"k": 1, "samples": 5})
    ensemble_team = make_model(ROLES, seed=7)  # the ensemble's own team weights
    path = tmp_path / "ensemble.pt"
    save_policy(path, ensemble_team.role_state_dicts(), meta={})
    declared = defence("ablation_ensemble").in_training(p, DefenceInputs(ensemble=path))
    assert declared.team_policy == path
    assert declared.message_ablation == {"k": 1, "samples": 5, "seed": 0}

    # as training_stage does: the malicious policy's adversary beside the ensemble's team
    trained = make_model(ROLES, message_ablation=declared.message_ablation)
    states = trained.role_state_dicts()
    states["cooperative"] = ensemble_team.role_state_dicts()["cooperative"]
    trained.load_role_state_dicts(states)
    deployed = make_model(ROLES)
    defence("ablation_ensemble").install(deployed, p, DefenceInputs(ensemble=path))
    obs, pos = inputs()
    td = make_td(obs, pos)
    with torch.no_grad():
        acted = trained(td)
    kept = acted.get(keys.ABLATION_KEPT)
    assert kept.shape == (6, 4, 5, 4)  # each receiver's 5 subsets of its senders
    team_kept = kept[:, TEAM]
    assert team_kept.sum(-1).eq(1).all()  # k = 1 of the three it hears
    acting = acted.get(trained.out_key)
    # the same draws of the same generator: the deployed defence's actions
    assert torch.allclose(acting, outputs(deployed, obs, pos))
    # PPO's minibatch replays the collected subsets, not fresh draws
    assert torch.allclose(outputs(trained, obs, pos, ABLATION_REPLAY=kept), acting)
    assert not torch.allclose(outputs(trained, obs, pos), acting)  # fresh draws differ


def test_the_filters_declare_the_deployed_rule(tmp_path):
    detector = tmp_path / "detector.pt"
    messages = torch.randn(2, 8, 3, 4).numpy()  # episodes, steps, agents, message dim
    adjacency = np.ones((2, 8, 3, 3), dtype=bool)
    make_detector("zscore", window=4).fit(messages, adjacency).save(detector)
    p = params()
    for name, rule in (("filter", p.detection.filter.rule), ("filter_robust", "median_mad")):
        declared = defence(name).in_training(p, DefenceInputs(detector=detector))
        assert declared.message_filter["rule"] == rule
        assert declared.message_filter["window"] == 4
        assert declared.adaptive_to == {"defence": name, "rule": rule}


@pytest.mark.parametrize("name", ["none", "oracle"])
def test_a_defence_no_attacker_can_be_trained_against_is_refused_naming_it(name):
    assert not type(defence(name)).trainable()
    with pytest.raises(ParamsError, match=rf"defence '{name}' cannot be trained against: "):
        defence(name).in_training(params(), DefenceInputs())


@pytest.mark.parametrize(
    ("listed", "message"),
    [
        (["firewall"], r"defences.adaptive=\['firewall'\].*unknown defence"),
        (["filter"], r"defences.adaptive=\['filter'\].*omniscient agent"),
        (["filter_robust", "filter_robust"], r"defences.adaptive.*repeat"),
    ],
)
def test_bad_adaptive_lists_are_refused_naming_the_key_and_value(listed, message):
    with pytest.raises(ParamsError, match=message):
        params(adaptive=listed)


def test_an_adaptive_target_must_be_deployed():
    with pytest.raises(ParamsError, match=r"defences.adaptive=.*median_aggregation is not in"):
        params(run=["none", "filter"], adaptive=["median_aggregation"])


def test_every_trainable_defence_has_its_adaptive_attack_and_meets_every_defence(tmp_path):
    p = params()
    by_defence = adaptive_attacks(p)
    trainable = [d for d in p.defences.run if type(defence(d)).trainable()]
    assert list(by_defence) == trainable
    assert by_defence["filter"] == "omniscient"
    assert trained_adaptive(p) == [adaptive_attack(d) for d in p.defences.adaptive]
    found = {a.name: a for a in attacks(p, "vip", tmp_path / "team.pt", tmp_path / "adv")}
    for target, name in by_defence.items():
        assert found[name].target == target
        assert found[name].adversaries == 1
    assert found["adaptive_ablation_ensemble"].agent_type == "malicious"
    assert found["adaptive_ablation_ensemble"].policy == (
        tmp_path / "adv" / "adaptive_ablation_ensemble" / "seed_0" / "policy.pt"
    )
    assert not found["adaptive_median_aggregation"].logged_elsewhere
    assert found["omniscient"].logged_elsewhere


def test_an_attacker_trained_against_another_defence_or_k_is_refused(tmp_path):
    p = params()
    path = tmp_path / "adv" / "adaptive_ablation_ensemble" / "seed_0" / "policy.pt"
    found = {a.name: a for a in attacks(p, "vip", tmp_path / "team.pt", tmp_path / "adv")}
    attack = found["adaptive_ablation_ensemble"]
    settings = defence("ablation_ensemble").adaptive_settings(p)
    save_policy(path, {}, meta={"adaptive_to": {"defence": "ablation_ensemble", **settings}})
    check_adaptive(attack, settings)
    other_k = {**settings, "k": settings["k"] + 1}
    with pytest.raises(PolicyFileError, match=r"trained against .*'k': 2.*not .*'k': 3"):
        check_adaptive(attack, other_k)
    save_policy(path, {}, meta={"adaptive_to": {"defence": "median_aggregation"}})
    with pytest.raises(PolicyFileError, match=r"median_aggregation.*re-run"):
        check_adaptive(attack, settings)
