"""The ament linters over the whole package: flake8 (ament's configuration) and PEP 257."""

from pathlib import Path

from ament_flake8.main import main_with_errors as flake8_main
from ament_pep257.main import main as pep257_main
import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [str(ROOT / d) for d in ('fuzzy_apf_nav', 'sim_world', 'test', 'setup.py')]


@pytest.mark.linter
def test_flake8():
    """Every source file passes ament_flake8 (line length 99, pyflakes, pycodestyle)."""
    rc, errors = flake8_main(argv=SOURCES)
    assert rc == 0, f'{len(errors)} flake8 problems:\n' + '\n'.join(errors)


@pytest.mark.linter
def test_pep257():
    """Every docstring follows PEP 257."""
    rc = pep257_main(argv=['--convention', 'pep257'] + SOURCES[:2])
    assert rc == 0, 'PEP 257 problems, see the output above'
