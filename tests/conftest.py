"""Test configuration: a fixed, derandomized Hypothesis profile ("ci"), so
that the property tests draw the same examples on every run (deterministic
CI); no deadline, because the first example of a test may compile numba
kernels."""
from hypothesis import HealthCheck, settings

settings.register_profile("ci", derandomize=True, max_examples=40, deadline=None,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci")

LONGEST_FIRST = ("test_golden.py", "test_notebooks.py", "test_bad_input.py")
"""Files that wait on long subprocess runs (the full derivation, the four
notebooks, the command-line corpus): collected first, so that with
``-n 2 --dist loadfile`` each starts at once and the other worker works
through the short files meanwhile, instead of one of them ending the run
alone."""


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))
