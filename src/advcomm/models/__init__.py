"""The role-aware message-passing policy and its critic, one sub-network per role."""
