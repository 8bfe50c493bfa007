"""CLI command groups contributed by the core."""
