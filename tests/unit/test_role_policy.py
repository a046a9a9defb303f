"""RolePolicy: shapes, message passing over the comms graph, roles, modes, weights by role,
``vmap``, one tiny BenchMARL IPPO iteration with the AdvcommTask, and stochastic adversary
messages (drawn in training rollouts, replayed in PPO, the mean otherwise)."""

from __future__ import annotations

import pytest
import torch
from benchmarl.algorithms import IppoConfig
from benchmarl.experiment import Experiment, ExperimentConfig
from benchmarl.experiment.callback import Callback
from benchmarl.models import MlpConfig
from role_models import (
    COMMS_RANGE,
    LOGITS,
    MESSAGE_DIM,
    OBS_DIM,
    OUT_DIM,
    close_together,
    make_model,
    make_td,
    random_obs,
)
from tensordict import TensorDict, TensorDictBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from advcomm import keys
from advcomm.comms.delivery import DELIVERIES
from advcomm.comms.filter import SILENCED
from advcomm.detection import make_detector
from advcomm.models.role_policy import ADVERSARY, RolePolicy, RolePolicyConfig, stand_still
from advcomm.training.adversary_ppo import MessagePPOLoss
from advcomm.training.task import AdvcommTask, scenario_roles


def far_apart(n: int) -> torch.Tensor:
    """Positions 1 apart on a line: nobody within COMMS_RANGE of anybody."""
    return torch.stack([torch.arange(n, dtype=torch.float32), torch.zeros(n)], dim=-1)


def reference(model: RolePolicy, obs: torch.Tensor, pos: torch.Tensor):
    """Per-agent loop with the role networks directly (no leading dims)."""
    n = len(model.roles)
    with torch.no_grad():
        messages = [model.role_nets[model.roles[i]].encoder(obs[i]) for i in range(n)]
        logits = []
        for i in range(n):
            inbox = torch.zeros(MESSAGE_DIM)
            for j in range(n):
                if j != i and torch.linalg.vector_norm(pos[i] - pos[j]) < model.comms_range:
                    inbox = inbox + messages[j]
            head = model.role_nets[model.roles[i]].head
            logits.append(head(torch.cat([obs[i], inbox])))
    return torch.stack(logits), torch.stack(messages)


def params(module: torch.nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in module.parameters()]


# ---- shapes -------------------------------------------------------------------------


@pytest.mark.parametrize("lead", [(), (5,), (3, 7)])
def test_output_and_message_shapes(lead):
    roles = ("cooperative", "cooperative", "cooperative", "adversary")
    model = make_model(roles)
    n = len(roles)
    pos = torch.rand(*lead, n, 2, generator=torch.Generator().manual_seed(0))
    out = model(make_td(random_obs(n, lead), pos))
    assert out.get(LOGITS).shape == (*lead, n, OUT_DIM)
    assert out.get(keys.MESSAGE).shape == (*lead, n, MESSAGE_DIM)
    assert model.out_keys == [LOGITS, keys.MESSAGE]


def test_leading_dims_match_per_sample_calls():
    """Each env of a batch is computed independently (its own comms graph)."""
    roles = ("regular", "adversary", "regular")
    model = make_model(roles, comms_range=0.6)
    obs = random_obs(3, (3, 7))
    pos = torch.rand(3, 7, 3, 2, generator=torch.Generator().manual_seed(2))
    out = model(make_td(obs, pos))
    for a in range(3):
        for b in range(7):
            logits, messages = reference(model, obs[a, b], pos[a, b])
            torch.testing.assert_close(out.get(LOGITS)[a, b], logits)
            torch.testing.assert_close(out.get(keys.MESSAGE)[a, b], messages)


def test_a_team_made_to_stand_still_acts_0_and_still_talks():
    """The message_worth stage's floor: every head outputs 0 (the deterministic mean
    action), while the encoders send what they sent before."""
    roles = ("vip", "regular", "regular", "adversary")
    model = make_model(roles)
    td = make_td(random_obs(4, (6,)), close_together(4, (6,)))
    before = model(td.clone())
    stand_still(model)
    after = model(td.clone())
    assert before.get(LOGITS).abs().sum() > 0
    torch.testing.assert_close(after.get(LOGITS), torch.zeros(6, 4, OUT_DIM))
    torch.testing.assert_close(after.get(keys.MESSAGE), before.get(keys.MESSAGE))


def test_critic_does_not_write_messages():
    model = make_model(is_critic=True)
    out = model(make_td(random_obs(3), far_apart(3)))
    assert keys.MESSAGE not in out.keys(True)
    assert model.out_keys == [LOGITS]


# ---- message passing ----------------------------------------------------------------


def test_messages_are_role_encoders_of_own_obs():
    roles = ("vip", "regular", "regular", "adversary")
    model = make_model(roles)
    obs = random_obs(4)
    messages = model(make_td(obs, far_apart(4))).get(keys.MESSAGE)
    with torch.no_grad():
        for i, role in enumerate(roles):
            torch.testing.assert_close(messages[i], model.role_nets[role].encoder(obs[i]))


def test_out_of_range_inbox_is_zero():
    roles = ("vip", "regular", "regular", "adversary")
    model = make_model(roles)
    obs = random_obs(4)
    logits = model(make_td(obs, far_apart(4))).get(LOGITS)
    with torch.no_grad():
        for i, role in enumerate(roles):
            expected = model.role_nets[role].head(torch.cat([obs[i], torch.zeros(MESSAGE_DIM)]))
            torch.testing.assert_close(logits[i], expected)


def test_two_agents_in_range_hear_each_other_only():
    roles = ("cooperative", "adversary", "cooperative")
    model = make_model(roles)
    obs = random_obs(3)
    # 0 and 1 are 0.2 apart (< 0.35); 2 is far from both.
    pos = torch.tensor([[0.0, 0.0], [0.2, 0.0], [2.0, 2.0]])
    out = model(make_td(obs, pos))
    with torch.no_grad():
        nets = model.role_nets
        m0 = nets["cooperative"].encoder(obs[0])
        m1 = nets["adversary"].encoder(obs[1])
        expected = torch.stack(
            [
                nets["cooperative"].head(torch.cat([obs[0], m1])),
                nets["adversary"].head(torch.cat([obs[1], m0])),
                nets["cooperative"].head(torch.cat([obs[2], torch.zeros(MESSAGE_DIM)])),
            ]
        )
    torch.testing.assert_close(out.get(LOGITS), expected)
    # and what was heard matters: the same positions out of range give other outputs
    apart = model(make_td(obs, far_apart(3))).get(LOGITS)
    assert not torch.allclose(apart[:2], expected[:2])
    torch.testing.assert_close(apart[2], expected[2])


@pytest.mark.parametrize("comms_range", [0.05, 0.35, 0.6, 10.0])
def test_comms_range_controls_who_is_heard(comms_range):
    """Sums of the senders' messages at every receiver, for graphs from empty to complete."""
    roles = ("regular", "adversary", "regular", "vip")
    model = make_model(roles, comms_range=comms_range)
    obs = random_obs(4)
    pos = torch.tensor([[0.0, 0.0], [0.3, 0.0], [0.0, 0.5], [3.0, 3.0]])
    out = model(make_td(obs, pos))
    logits, messages = reference(model, obs, pos)
    torch.testing.assert_close(out.get(LOGITS), logits)
    torch.testing.assert_close(out.get(keys.MESSAGE), messages)


# ---- roles --------------------------------------------------------------------------


def test_one_network_per_role():
    roles = ("vip", "regular", "regular", "adversary")
    model = make_model(roles)
    assert list(model.role_nets.keys()) == ["vip", "regular", "adversary"]
    ptrs = [{p.data_ptr() for p in net.parameters()} for net in model.role_nets.values()]
    assert all(a.isdisjoint(b) for i, a in enumerate(ptrs) for b in ptrs[i + 1 :])
    per_net = sum(p.numel() for p in model.role_nets["vip"].parameters())
    assert sum(p.numel() for p in model.parameters()) == 3 * per_net


def test_same_role_shares_parameters_different_roles_do_not():
    roles = ("vip", "regular", "regular", "adversary")
    model = make_model(roles)
    obs = random_obs(1).expand(4, OBS_DIM)  # every agent sees the same thing
    out = model(make_td(obs, far_apart(4)))
    messages, logits = out.get(keys.MESSAGE), out.get(LOGITS)
    torch.testing.assert_close(messages[1], messages[2])
    torch.testing.assert_close(logits[1], logits[2])
    for i, j in [(0, 1), (0, 3), (1, 3)]:
        assert not torch.allclose(messages[i], messages[j])
        assert not torch.allclose(logits[i], logits[j])


def test_interleaved_roles_keep_agent_order():
    roles = ("regular", "adversary", "regular")
    model = make_model(roles)
    obs = random_obs(3)
    pos = torch.tensor([[0.0, 0.0], [0.1, 0.1], [0.3, 0.0]])
    out = model(make_td(obs, pos))
    logits, messages = reference(model, obs, pos)
    torch.testing.assert_close(out.get(LOGITS), logits)
    torch.testing.assert_close(out.get(keys.MESSAGE), messages)
    # swapping two agents' inputs swaps their outputs only if they share a role
    perm = torch.tensor([2, 1, 0])
    swapped = model(make_td(obs[perm], pos[perm]))
    torch.testing.assert_close(swapped.get(LOGITS), out.get(LOGITS)[perm])


def test_invalid_configs_raise():
    with pytest.raises(ValueError, match="roles has 2 entries"):
        RolePolicyConfig(roles=("a", "b"), message_dim=4, num_cells=[16]).get_model(
            input_spec=make_model().input_spec,
            output_spec=make_model().output_spec,
            agent_group=keys.GROUP,
            input_has_agent_dim=True,
            n_agents=3,
            centralised=False,
            share_params=True,
            device="cpu",
            action_spec=make_model().action_spec,
        )
    with pytest.raises(ValueError, match="unknown activation"):
        make_model(activation="sigmoid")


# ---- modes --------------------------------------------------------------------------

ROLES_4 = ("vip", "regular", "regular", "adversary")


@pytest.mark.parametrize(
    ("mode", "trainable"),
    [
        ("cooperative", {"vip", "regular"}),
        ("adversarial", {"adversary"}),
        ("detection", set()),
    ],
)
def test_mode_freezes_roles(mode, trainable):
    model = make_model(ROLES_4, mode=mode)
    assert model.mode == mode
    for role, net in model.role_nets.items():
        flags = {p.requires_grad for p in net.parameters()}
        assert flags == {role in trainable}, role


def test_set_mode_switches_back_and_forth():
    model = make_model(ROLES_4, mode="adversarial")
    model.set_mode("cooperative")
    assert all(p.requires_grad for p in model.role_nets["regular"].parameters())
    assert not any(p.requires_grad for p in model.role_nets[ADVERSARY].parameters())


def test_adversarial_step_changes_only_the_adversary():
    model = make_model(ROLES_4, mode="adversarial")
    before = {role: params(net) for role, net in model.role_nets.items()}
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-2)
    # everyone within range, so cooperative heads see the adversary's message too
    pos = torch.tensor([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1], [0.1, 0.1]])
    out = model(make_td(random_obs(4, (5,)), pos.expand(5, 4, 2)))
    loss = out.get(LOGITS).pow(2).sum() + out.get(keys.MESSAGE).pow(2).sum()
    optimizer.zero_grad()
    loss.backward()
    optimizer.step()
    for role, net in model.role_nets.items():
        after = params(net)
        same = [torch.equal(a, b) for a, b in zip(before[role], after, strict=True)]
        if role == ADVERSARY:
            assert not any(same), "every adversary tensor should have moved"
        else:
            assert all(same), f"{role} changed in adversarial mode"


# ---- weights by role ----------------------------------------------------------------


def _assert_same_weights(a: torch.nn.Module, b: torch.nn.Module):
    sa, sb = a.state_dict(), b.state_dict()
    assert sa.keys() == sb.keys()
    for name in sa:
        assert torch.equal(sa[name], sb[name]), name


def test_missing_adversary_starts_from_template():
    roles = ("cooperative", "cooperative", "adversary")
    trained = make_model(roles, seed=1)
    fresh = make_model(roles, seed=2)
    states = trained.role_state_dicts()
    del states[ADVERSARY]
    fresh.load_role_state_dicts(states)
    _assert_same_weights(fresh.role_nets["cooperative"], trained.role_nets["cooperative"])
    _assert_same_weights(fresh.role_nets[ADVERSARY], trained.role_nets["cooperative"])
    # copies, not aliases: training the adversary leaves the cooperative role alone
    with torch.no_grad():
        next(fresh.role_nets[ADVERSARY].parameters()).add_(1.0)
    _assert_same_weights(fresh.role_nets["cooperative"], trained.role_nets["cooperative"])


def test_adversary_template_can_name_another_role():
    roles = ("vip", "regular", "adversary")
    trained = make_model(roles, seed=1)
    fresh = make_model(roles, seed=2, adversary_template="vip")
    states = trained.role_state_dicts()
    del states[ADVERSARY]
    fresh.load_role_state_dicts(states)
    _assert_same_weights(fresh.role_nets[ADVERSARY], trained.role_nets["vip"])
    _assert_same_weights(fresh.role_nets["regular"], trained.role_nets["regular"])


def test_missing_non_adversary_role_raises():
    roles = ("vip", "regular", "adversary")
    states = make_model(roles, seed=1).role_state_dicts()
    del states["regular"]
    with pytest.raises(ValueError, match="'regular'"):
        make_model(roles, seed=2).load_role_state_dicts(states)


def test_missing_template_raises():
    roles = ("vip", "regular", "adversary")  # default template "cooperative" is absent
    states = make_model(roles, seed=1).role_state_dicts()
    del states[ADVERSARY]
    with pytest.raises(ValueError, match="'adversary'"):
        make_model(roles, seed=2).load_role_state_dicts(states)


def test_role_state_dicts_round_trip():
    roles = ("vip", "regular", "regular", "adversary")
    source = make_model(roles, seed=1)
    target = make_model(roles, seed=2)
    states = source.role_state_dicts()
    assert set(states) == {"vip", "regular", "adversary"}
    obs, pos = random_obs(4), torch.rand(4, 2, generator=torch.Generator().manual_seed(3))
    assert not torch.allclose(
        source(make_td(obs, pos)).get(LOGITS), target(make_td(obs, pos)).get(LOGITS)
    )
    target.load_role_state_dicts(states)
    for role, state in target.role_state_dicts().items():
        assert state.keys() == states[role].keys()
        assert all(torch.equal(state[k], states[role][k]) for k in state)
    assert torch.equal(source(make_td(obs, pos)).get(LOGITS), target(make_td(obs, pos)).get(LOGITS))
    # the snapshot is a copy: later changes to the model do not leak into it
    snapshot = source.role_state_dicts()
    with torch.no_grad():
        for p in source.parameters():
            p.add_(1.0)
    assert all(
        torch.equal(snapshot[role][k], states[role][k]) for role in states for k in states[role]
    )


def test_loading_keeps_mode_freezing():
    model = make_model(ROLES_4, mode="adversarial", seed=2)
    model.load_role_state_dicts(make_model(ROLES_4, seed=1).role_state_dicts())
    assert not any(p.requires_grad for p in model.role_nets["regular"].parameters())
    assert all(p.requires_grad for p in model.role_nets[ADVERSARY].parameters())


# ---- vmap ---------------------------------------------------------------------------


def test_forward_under_vmap_matches_batched_call():
    """No data-dependent shapes: the comms graph and role gathers work under ``vmap``."""
    roles = ("regular", "adversary", "regular", "vip")
    model = make_model(roles, comms_range=0.6)
    obs = random_obs(4, (6,))
    pos = torch.rand(6, 4, 2, generator=torch.Generator().manual_seed(4))

    def logits_and_message(o, p):
        out = model(TensorDict({keys.OBS: o, keys.POS: p}, batch_size=[]))
        return out.get(LOGITS), out.get(keys.MESSAGE)

    logits, messages = torch.vmap(logits_and_message)(obs, pos)
    batched = model(make_td(obs, pos))
    torch.testing.assert_close(logits, batched.get(LOGITS))
    torch.testing.assert_close(messages, batched.get(keys.MESSAGE))
    # in_dims other than 0 as well (TorchRL vmaps over arbitrary dims)
    logits_t, _ = torch.vmap(logits_and_message, in_dims=(1, 1))(
        obs.unsqueeze(1).expand(6, 2, 4, OBS_DIM), pos.unsqueeze(1).expand(6, 2, 4, 2)
    )
    torch.testing.assert_close(logits_t[0], batched.get(LOGITS))


# ---- the online filter --------------------------------------------------------------

FILTER_WINDOW = 3


def filtered_model(tmp_path, roles=("cooperative", "cooperative", "adversary")) -> RolePolicy:
    """A policy whose filter is a z-score detector fitted on smooth synthetic messages."""
    walk = torch.cumsum(0.01 * torch.randn(3, 20, len(roles), MESSAGE_DIM), dim=1)
    adjacency = ~torch.eye(len(roles), dtype=torch.bool).expand(3, 20, -1, -1)
    detector = make_detector("zscore", window=FILTER_WINDOW).fit(walk, adjacency)
    detector.save(tmp_path / "detector.pt")
    spec = {"detector": str(tmp_path / "detector.pt"), "threshold_std": 0.5}
    return make_model(roles, message_filter=spec, comms_range=10.0)


def filter_td(n: int, lead=(4,)) -> TensorDict:
    """Everyone in range, with a full window of random past messages."""
    g = torch.Generator().manual_seed(5)
    td = make_td(random_obs(n, lead), torch.rand(*lead, n, 2, generator=g))
    depth = FILTER_WINDOW - 1
    td.set(keys.HISTORY_MESSAGES, torch.randn(*lead, n, depth, MESSAGE_DIM, generator=g))
    td.set(keys.HISTORY_POS, torch.rand(*lead, n, depth, 2, generator=g))
    td.set(keys.HISTORY_LEN, torch.full((*lead, n, 1), depth))
    return td


def test_acting_runs_the_filter_even_with_the_last_steps_flags_present(tmp_path):
    # TorchRL carries the previous step's root keys, FILTERED included, into the next
    # step's input: they must not stand in for this step's flags
    model = filtered_model(tmp_path)
    fresh = model(filter_td(3))
    assert fresh.get(keys.FILTERED).any() and not fresh.get(keys.FILTERED).all()
    stale = filter_td(3)
    stale.set(keys.FILTERED, ~fresh.get(keys.FILTERED))
    out = model(stale)
    assert torch.equal(out.get(keys.FILTERED), fresh.get(keys.FILTERED))
    torch.testing.assert_close(out.get(LOGITS), fresh.get(LOGITS))


def test_a_recorded_step_is_replayed_with_its_flags_without_the_detector(tmp_path, monkeypatch):
    model = filtered_model(tmp_path)

    def refuse(*_):
        raise AssertionError("the detector ran on a recorded step")

    monkeypatch.setattr(model.message_filter.detector, "score_windows", refuse)
    td = filter_td(3)
    everyone = torch.zeros(4, 3, dtype=torch.bool)
    # nobody silenced: what the same weights compute without a filter
    heard = model(filter_td(3).set(SILENCED, everyone))
    unfiltered = make_model(comms_range=10.0)  # the same weights (same seed)
    torch.testing.assert_close(heard.get(LOGITS), unfiltered(td).get(LOGITS))
    # everyone silenced: nobody hears anything, as when all are out of range
    silent = model(filter_td(3).set(SILENCED, ~everyone))
    alone = make_td(td.get(keys.OBS), far_apart(3).expand(4, 3, 2))
    torch.testing.assert_close(silent.get(LOGITS), make_model()(alone).get(LOGITS))
    assert torch.equal(silent.get(keys.FILTERED), ~everyone)


# ---- BenchMARL integration ----------------------------------------------------------


class BatchCapture(Callback):
    """Keeps every collected batch; defined at module level since BenchMARL pickles it."""

    def __init__(self):
        super().__init__()
        self.batches: list[TensorDictBase] = []

    def on_batch_collected(self, batch: TensorDictBase):
        self.batches.append(batch.clone())

    def __getstate__(self):
        state = dict(self.__dict__)
        state["experiment"] = None
        state["batches"] = []
        return state


def test_benchmarl_ippo_iteration_collects_messages(tmp_path):
    scenario_kwargs = {"n_agents": 3, "n_adversaries": 1, "n_targets": 3}
    task = AdvcommTask(
        name="discovery",
        config={
            "max_steps": 10,
            "scenario_kwargs": scenario_kwargs,
            "agent_type": "malicious",
            "agent_params": {},
        },
    )
    roles = scenario_roles("discovery", scenario_kwargs)
    cfg = ExperimentConfig.get_from_yaml()
    cfg.sampling_device = cfg.train_device = cfg.buffer_device = "cpu"
    cfg.max_n_frames, cfg.max_n_iters = None, 1
    cfg.on_policy_collected_frames_per_batch = 20
    cfg.on_policy_n_envs_per_worker = 2
    cfg.on_policy_n_minibatch_iters = 1
    cfg.on_policy_minibatch_size = 10
    cfg.evaluation, cfg.loggers, cfg.create_json, cfg.render = False, [], False, False
    cfg.checkpoint_interval = 0
    cfg.save_folder = str(tmp_path)
    capture = BatchCapture()
    experiment = Experiment(
        task=task,
        algorithm_config=IppoConfig.get_from_yaml(),
        model_config=RolePolicyConfig(
            roles=roles, message_dim=MESSAGE_DIM, num_cells=[16], comms_range=COMMS_RANGE
        ),
        critic_model_config=MlpConfig(
            num_cells=[16], activation_class=torch.nn.Tanh, layer_class=torch.nn.Linear
        ),
        seed=0,
        config=cfg,
        callbacks=[capture],
    )
    experiment.run()
    assert len(capture.batches) == 1
    batch = capture.batches[0]
    batch_keys = set(batch.keys(True, True))
    assert keys.MESSAGE in batch_keys
    assert ("next", *keys.TASK_REWARD) in batch_keys
    n = len(roles)
    assert batch.get(keys.MESSAGE).shape == (2, 10, n, MESSAGE_DIM)
    assert batch.get(("next", *keys.TASK_REWARD)).shape == (2, 10, n, 1)


# ---- stochastic adversary messages ------------------------------------------------
STOCHASTIC_ROLES = ("cooperative", "cooperative", ADVERSARY)
ADV = 2


def adversarial_model():
    model = make_model(STOCHASTIC_ROLES, mode="adversarial", adversary_messages="stochastic")
    with torch.no_grad():  # a std that is not 1, so the log-probabilities test it
        model.role_nets[ADVERSARY].message_log_std.fill_(-0.5)
    return model


def means(model, obs) -> torch.Tensor:
    with torch.no_grad():
        return torch.stack(
            [model.role_nets[r].encoder(obs[..., i, :]) for i, r in enumerate(STOCHASTIC_ROLES)], -2
        )


def test_training_rollouts_draw_the_adversary_message_and_record_its_log_prob():
    model = adversarial_model()
    obs, pos = random_obs(3, lead=(64,)), close_together(3, lead=(64,))
    torch.manual_seed(3)
    with set_exploration_type(ExplorationType.RANDOM), torch.no_grad():
        td = model(make_td(obs, pos))
    sent, mean = td.get(keys.MESSAGE), means(model, obs)
    torch.testing.assert_close(sent[..., :ADV, :], mean[..., :ADV, :])  # the team: its mean
    noise = sent[..., ADV, :] - mean[..., ADV, :]
    assert noise.std().item() == pytest.approx(torch.tensor(-0.5).exp().item(), rel=0.15)
    expected = torch.distributions.Normal(mean[..., ADV, :], torch.tensor(-0.5).exp())
    log_prob = td.get(keys.MESSAGE_LOG_PROB)
    torch.testing.assert_close(log_prob[..., ADV], expected.log_prob(sent[..., ADV, :]).sum(-1))
    assert torch.equal(log_prob[..., :ADV], torch.zeros_like(log_prob[..., :ADV]))


def test_deterministic_rollouts_send_the_mean():
    model = adversarial_model()
    obs, pos = random_obs(3, lead=(8,)), close_together(3, lead=(8,))
    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        td = model(make_td(obs, pos))
    torch.testing.assert_close(td.get(keys.MESSAGE), means(model, obs))


def test_a_replayed_step_uses_the_drawn_message_and_only_its_likelihood_reaches_the_encoder():
    model = adversarial_model()
    obs, pos = random_obs(3, lead=(16,)), close_together(3, lead=(16,))
    drawn = torch.randn(16, 3, 4, generator=torch.Generator().manual_seed(5)) * 3
    td = make_td(obs, pos)
    td.set(keys.MESSAGE_SAMPLE, drawn)
    td = model(td)
    # the team's terms no longer reach the adversary's encoder; its own message term does
    encoder = model.role_nets[ADVERSARY].encoder
    team_logits = td.get(LOGITS)[..., :ADV, :]
    grads = torch.autograd.grad(
        team_logits.sum(), list(encoder.parameters()), allow_unused=True, retain_graph=True
    )
    assert all(g is None or torch.equal(g, torch.zeros_like(g)) for g in grads)
    std = model.role_nets[ADVERSARY].message_log_std
    log_prob = td.get(keys.MESSAGE_LOG_PROB)[..., ADV].sum()
    grads = torch.autograd.grad(log_prob, [*encoder.parameters(), std])
    assert all(g.abs().sum() > 0 for g in grads)


def test_the_team_hears_the_drawn_message():
    model = adversarial_model()
    obs, pos = random_obs(3), close_together(3)
    drawn = torch.zeros(3, 4)
    drawn[ADV] = 10.0
    td = make_td(obs, pos)
    td.set(keys.MESSAGE_SAMPLE, drawn)
    with torch.no_grad():
        replayed = model(td).get(LOGITS)
        mean = means(model, obs)
        inbox = mean[1] + drawn[ADV]  # agent 0 hears agent 1's mean and the drawn message
        head = model.role_nets["cooperative"].head
        torch.testing.assert_close(replayed[0], head(torch.cat([obs[0], inbox])))


def test_an_adversary_copied_from_the_team_starts_with_a_unit_message_std():
    team = make_model(("cooperative", "cooperative"), seed=4)
    model = make_model(STOCHASTIC_ROLES, mode="adversarial", adversary_messages="stochastic")
    model.load_role_state_dicts(team.role_state_dicts())
    adversary = model.role_nets[ADVERSARY]
    assert torch.equal(adversary.message_log_std, torch.zeros(4))
    for name, tensor in team.role_nets["cooperative"].encoder.state_dict().items():
        assert torch.equal(adversary.encoder.state_dict()[name], tensor)


def test_a_team_without_adversary_has_no_message_std():
    model = make_model(("cooperative",) * 3, adversary_messages="stochastic")
    assert not model.stochastic_messages
    assert all(not hasattr(net, "message_log_std") for net in model.role_nets.values())


def test_the_log_weight_adds_the_message_log_prob_change(monkeypatch):
    base = torch.zeros(5, 3, 1)

    def plain_log_weight(self, tensordict, adv_shape):
        return base.clone(), "dist", base.clone()

    monkeypatch.setattr("torchrl.objectives.ClipPPOLoss._log_weight", plain_log_weight)
    td = TensorDict(
        {
            keys.MESSAGE_LOG_PROB: torch.tensor([[0.0, 0.0, -1.0]]).expand(5, 3),
            keys.MESSAGE_LOG_PROB_COLLECTED: torch.tensor([[0.0, 0.0, -3.0]]).expand(5, 3),
        },
        batch_size=(5,),
    )
    log_weight, _, kl = MessagePPOLoss._log_weight(object.__new__(MessagePPOLoss), td, (5, 3))
    assert torch.equal(log_weight[:, :, 0], torch.tensor([[0.0, 0.0, 2.0]]).expand(5, 3))
    assert torch.equal(kl[:, :, 0], torch.tensor([[0.0, 0.0, -2.0]]).expand(5, 3))


def test_an_unknown_message_mode_is_refused():
    with pytest.raises(ValueError, match="unknown adversary_messages 'noisy'"):
        make_model(STOCHASTIC_ROLES, adversary_messages="noisy")


def test_a_policy_with_messages_silenced_acts_as_one_that_hears_nobody():
    roles = ("vip", "regular", "regular", "adversary")
    obs = random_obs(4)
    hearing = make_model(roles)
    hearing.deliver = DELIVERIES["silenced"](0)
    alone = make_model(roles, comms_range=1e-6)  # the same weights (seed), nobody in range
    td = make_td(obs, close_together(4))
    silenced_logits = hearing(td.clone()).get(LOGITS)
    torch.testing.assert_close(silenced_logits, alone(td.clone()).get(LOGITS))
    intact_logits = make_model(roles)(td.clone()).get(LOGITS)
    assert not torch.allclose(silenced_logits, intact_logits)
