import pytest


@pytest.fixture(scope="session")
def strategy_reference(tmp_path_factory):
    """The strategies' reference database (`strategy_runs.make_reference`: one process, whole
    runs), built once for the modules that compare against it (skipped without the extras the
    strategies use)."""
    from tests.runs.strategy_runs import make_reference

    return make_reference(tmp_path_factory)
