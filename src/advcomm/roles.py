"""Role names every part of the pipeline shares: scenarios assign them, logs record them,
tables label columns by them. Kept free of torch and VMAS so table stages start fast."""

COOPERATIVE = "cooperative"
VIP = "vip"
REGULAR = "regular"
ADVERSARY = "adversary"
