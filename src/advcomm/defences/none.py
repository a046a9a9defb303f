"""Defence ``none``: messages as sent, the baseline every defence is compared with."""

from advcomm.defences.base import MessageDefence


class NoDefence(MessageDefence):
    name = "none"
