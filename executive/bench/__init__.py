"""Benchmarks of ``regrasp bench <name>``: one module per benchmark, each with ``NAME``-less
``add_arguments(parser)`` and ``run(args) -> int`` (discovered by executive/commands/bench.py)."""
