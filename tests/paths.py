"""Where the tests' inputs are: the repository, the catalogue, the corpus, the bad files.

Every test module takes its paths from here (tests/ is on sys.path through pyproject's
`pythonpath`), so that moving a test file never changes what it reads.
"""
from pathlib import Path

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
CATALOGUE = ROOT / "mechanisms"  # the catalogue users run (mechanisms/*.yaml)
CORPUS = TESTS / "corpus"  # hostile and degenerate inputs that must be handled
BAD = TESTS / "bad"  # files the loader must refuse, each with a located error
LITERATURE = TESTS / "literature"  # mechanisms built from the literature, with facts
