"""advcomm: adversarial communication in MARL, detected on temporal communication graphs."""

__version__ = "0.1.0"
