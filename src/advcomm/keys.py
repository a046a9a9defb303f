"""TensorDict keys shared by every stage, so producers and consumers cannot drift apart.

All agents of a scenario form one BenchMARL group named ``agents`` (cross-role messages
need a single communication graph), so per-agent data lives under ``("agents", ...)``.
"""

GROUP = "agents"

OBSERVATION = (GROUP, "observation")
# The policy's input features: own position, own velocity, LIDAR readings (zero-padded
# to the widest sensor suite of the scenario so that all roles share one group).
OBS = (GROUP, "observation", "obs")
# Position and velocity, kept apart from "obs" for the communication graph
# (BenchMARL's GNN ``position_key`` / ``velocity_key`` convention).
POS = (GROUP, "observation", "pos")
VEL = (GROUP, "observation", "vel")

REWARD = (GROUP, "reward")
# The environment's reward before an agent type's rewrite (reports use this one).
TASK_REWARD = (GROUP, "task_reward")

# What every agent transmitted at this step, written by the policy model.
MESSAGE = (GROUP, "message")

# The last W-1 messages and positions of every agent (MessageHistory transform), and how
# many of those steps are real (the rest are zeros after a reset).
HISTORY_MESSAGES = (GROUP, "observation", "message_history")
HISTORY_POS = (GROUP, "observation", "pos_history")
HISTORY_LEN = (GROUP, "observation", "history_len")

# Which agents the online filter silenced at this step, written by the policy model.
FILTERED = (GROUP, "filtered")

# Stochastic adversary messages (``training.adversary_messages: stochastic``): each agent's
# log-probability of the message it sent (0 for the team), written by the policy; and, in
# a training batch, the messages as sent and their log-probabilities at collection.
MESSAGE_LOG_PROB = (GROUP, "message_log_prob")
MESSAGE_SAMPLE = (GROUP, "message_sample")
MESSAGE_LOG_PROB_COLLECTED = (GROUP, "message_log_prob_collected")

# Message ablation (the ablation ensemble's training): which heard senders each receiver
# kept at this step, bool [..., A, A], written by the policy while acting; and, in a
# training batch only, a copy the policy replays instead of drawing again (see
# ``advcomm.training.ablation_in_batch``).
ABLATION_KEPT = (GROUP, "ablation_kept")
ABLATION_REPLAY = (GROUP, "ablation_replay")
