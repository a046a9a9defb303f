"""The role-aware message-passing policy."""
