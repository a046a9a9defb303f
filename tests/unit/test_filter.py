"""The online filter's rules, its causal window, and the message-history transform."""

import pytest
import torch
from torchrl.envs import TransformedEnv
from torchrl.envs.libs.vmas import VmasEnv
from torchrl.envs.utils import MarlGroupMapType

from advcomm import keys
from advcomm.comms.filter import MessageFilter, outliers
from advcomm.comms.history import MessageHistory
from advcomm.scenarios import discovery


def test_thesis_rule_flags_scores_beyond_one_std_both_ways():
    scores = torch.tensor([[1.0, 1.0, 1.0, 1.0, 3.0], [1.0, 1.0, 1.0, 1.0, -1.0]])
    assert outliers(scores).tolist() == [[False] * 4 + [True], [False] * 4 + [True]]


def test_threshold_is_in_units_of_std():
    scores = torch.tensor([[0.0, 1.0, 2.0, 3.0, 4.0]])  # std sqrt(2): |x-2| > 1.41
    assert outliers(scores, threshold_std=1.0).tolist() == [[True, False, False, False, True]]
    assert not outliers(scores, threshold_std=1.5).any()


def test_thesis_rule_breaks_when_adversaries_are_the_majority():
    # three adversaries at 3 among two cooperative agents at 0: the mean moves towards the
    # adversaries, so the cooperative minority is flagged; the robust rule does no better,
    # which is exactly what the thesis's H6 finding predicts
    scores = torch.tensor([[0.0, 0.0, 3.0, 3.0, 3.0]])
    assert outliers(scores).tolist() == [[True, True, False, False, False]]


def test_robust_rule_ignores_a_single_extreme_score():
    scores = torch.tensor([[1.0, 1.2, 0.8, 1.1, 0.9, 50.0]])  # median 1, MAD-std 0.148
    flagged = outliers(scores, threshold_std=2.0, rule="median_mad")
    assert flagged.tolist() == [[False] * 5 + [True]]


def test_per_role_normalisation_keeps_a_different_role_unflagged():
    # the VIP always scores higher than the regular agents: without per-role
    # normalisation it is flagged for being a VIP
    scores = torch.tensor([[5.0, 1.0, 1.1, 0.9, 3.0]])
    roles = ("vip", "regular", "regular", "regular", "regular")
    assert outliers(scores)[0, 0]
    flagged = outliers(scores, groups=roles)
    assert not flagged[0, 0] and flagged[0, 4]


def test_unknown_rule_is_named():
    with pytest.raises(ValueError, match="unknown filter rule 'mode'"):
        outliers(torch.ones(1, 3), rule="mode")


class NormScorer:
    """Scores an agent by the mean norm of its messages in the window (a known answer)."""

    window = 3

    def score_windows(self, messages, adjacency):
        assert messages.shape[1:3] == (3, 4) and adjacency.shape[1:] == (3, 4, 4)
        return messages.norm(dim=-1).mean(dim=1)


def test_filter_silences_the_outlier_once_a_full_window_exists():
    flt = MessageFilter(NormScorer(), comms_range=1.0)
    messages = torch.ones(2, 4, 5)
    messages[:, 3] *= 10  # agent 3 shouts
    pos = torch.zeros(2, 4, 2)
    history = torch.ones(2, 4, 2, 5)
    full = torch.full((2, 4, 1), 2)
    silenced = flt(messages, pos, history, torch.zeros(2, 4, 2, 2), full)
    assert silenced.tolist() == [[False, False, False, True]] * 2
    # right after a reset (history shorter than W-1) nobody is silenced
    early = flt(messages, pos, history, torch.zeros(2, 4, 2, 2), torch.ones(2, 4, 1))
    assert not early.any()


class CountingScorer(NormScorer):
    def __init__(self):
        self.calls = 0

    def score_windows(self, messages, adjacency):
        self.calls += 1
        return super().score_windows(messages, adjacency)


def test_filter_runs_no_detector_until_some_env_has_a_full_window():
    scorer = CountingScorer()
    flt = MessageFilter(scorer, comms_range=1.0)
    messages = torch.ones(2, 4, 5)
    messages[:, 3] *= 10
    past = (torch.ones(2, 4, 2, 5), torch.zeros(2, 4, 2, 2))
    early = torch.ones(2, 4, 1, dtype=torch.long)  # W-2 steps so far in both envs
    assert not flt(messages, torch.zeros(2, 4, 2), *past, early).any()
    assert scorer.calls == 0
    one_full = torch.tensor([2, 1]).reshape(2, 1, 1).expand(2, 4, 1)
    silenced = flt(messages, torch.zeros(2, 4, 2), *past, one_full)
    assert scorer.calls == 1
    assert silenced.tolist() == [[False, False, False, True], [False] * 4]


def test_message_history_rolls_and_resets():
    env = TransformedEnv(
        VmasEnv(
            scenario=discovery.Scenario(),
            num_envs=2,
            seed=0,
            max_steps=50,
            group_map=MarlGroupMapType.ALL_IN_ONE_GROUP,
            n_agents=3,
        ),
        MessageHistory(window=3, message_dim=2),
    )
    check_env_specs_with_messages(env)
    td = env.reset()
    assert td.get(keys.HISTORY_MESSAGES).shape == (2, 3, 2, 2)
    assert (td.get(keys.HISTORY_LEN) == 0).all()
    sent = []
    for step in range(3):
        message = torch.full((2, 3, 2), float(step + 1))
        sent.append(message)
        td.set(keys.MESSAGE, message)
        td.set((keys.GROUP, "action"), torch.zeros(2, 3, 2))
        td = env.step(td)["next"]
    history = td.get(keys.HISTORY_MESSAGES)
    assert torch.equal(history[..., 0, :], sent[1]) and torch.equal(history[..., 1, :], sent[2])
    assert (td.get(keys.HISTORY_LEN) == 2).all()
    assert torch.allclose(td.get(keys.HISTORY_POS)[..., -1, :], td.get(keys.POS), atol=0.1)
    td.set("_reset", torch.tensor([[True], [False]]))
    reset = env.reset(td)
    assert (reset.get(keys.HISTORY_LEN)[0] == 0).all()
    assert (reset.get(keys.HISTORY_LEN)[1] == 2).all()
    assert torch.equal(reset.get(keys.HISTORY_MESSAGES)[1], history[1])


def check_env_specs_with_messages(env):
    """check_env_specs with a policy that also writes the messages the transform reads."""

    def policy(td):
        td.set((keys.GROUP, "action"), env.full_action_spec[keys.GROUP, "action"].rand())
        td.set(keys.MESSAGE, torch.randn(*env.batch_size, 3, 2))
        return td

    rollout = env.rollout(4, policy)
    assert rollout.get(("next", *keys.HISTORY_MESSAGES)).shape == (2, 4, 3, 2, 2)
    assert env.full_observation_spec[keys.HISTORY_MESSAGES].shape == (2, 3, 2, 2)
