"""Defence ``median_aggregation``: the policy sums the messages an agent hears; this
replaces the sum by their count times their coordinate-wise median
(:func:`advcomm.comms.delivery.count_times_median`), so one loud sender cannot move it
far. No training: the cheap robust baseline. The adversaries keep the sum.

An attacker trained against it meets the same delivery in its training rollouts."""

from __future__ import annotations

from advcomm.comms.delivery import TEAM_DELIVERIES, for_the_team
from advcomm.defences.base import AdaptiveTraining, DefenceInputs, MessageDefence
from advcomm.models.role_policy import RolePolicy
from advcomm.params import Params

DELIVERY = "median"


class MedianAggregation(MessageDefence):
    name = "median_aggregation"

    def install(self, model: RolePolicy, params: Params, inputs: DefenceInputs) -> None:
        model.deliver = for_the_team(TEAM_DELIVERIES[DELIVERY], model.adversary_rows)

    def in_training(self, params: Params, inputs: DefenceInputs) -> AdaptiveTraining:
        return AdaptiveTraining(self.name, self.adaptive_settings(params), team_delivery=DELIVERY)
