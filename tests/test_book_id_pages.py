"""nbval of the two intrinsic-dimension pages, the slowest of the committed pages CI re-executes; a module of
their own so that ``--dist loadfile`` runs them beside ``test_book_notebooks.py`` rather than after it."""

import pytest
from test_book_notebooks import reproduce


@pytest.mark.parametrize("page", ["intrinsic_dimension_panda.ipynb", "intrinsic_dimension_ur5.ipynb"])
def test_committed_id_page_reproduces(page, tmp_path):
    reproduce(page, tmp_path)
