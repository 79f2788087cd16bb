"""Statistics over runs: success rates with intervals, computational effort, comparisons,
the beta model of final fitness."""
from evorobo._lazy import lazy  # noqa: E402

_NAMES = {
    "success_rate": "evorobo.stats.rates",
    "clopper_pearson": "evorobo.stats.rates",
    "beta_posterior": "evorobo.stats.rates",
    "interval": "evorobo.stats.rates",
    "two_proportions": "evorobo.stats.rates",
    "success_curve": "evorobo.stats.effort",
    "minimum_effort": "evorobo.stats.effort",
    "effort_interval": "evorobo.stats.effort",
    "kim_effort": "evorobo.stats.effort",
    "fisher": "evorobo.stats.compare",
    "mann_whitney": "evorobo.stats.compare",
    "holm": "evorobo.stats.compare",
    "pairwise": "evorobo.stats.compare",
    "fit_beta": "evorobo.stats.beta_model",
    "success_probability": "evorobo.stats.beta_model",
    "summarise": "evorobo.stats.summary",
}
__all__ = ["success_rate", "clopper_pearson", "beta_posterior", "interval", "two_proportions",
           "success_curve", "minimum_effort", "effort_interval", "kim_effort", "fisher",
           "mann_whitney", "holm", "pairwise", "fit_beta", "success_probability", "summarise"]

# Static tools (mypy, pyright, editors) read TYPE_CHECKING as true and see the names
# imported; at run time each is imported on first use (`evorobo._lazy`), so importing
# the package stays light. (A constant, so that the package does not import typing.)
TYPE_CHECKING = False
if TYPE_CHECKING:
    from evorobo.stats.beta_model import fit_beta, success_probability
    from evorobo.stats.compare import fisher, holm, mann_whitney, pairwise
    from evorobo.stats.effort import effort_interval, kim_effort, minimum_effort, success_curve
    from evorobo.stats.rates import (
        beta_posterior,
        clopper_pearson,
        interval,
        success_rate,
        two_proportions,
    )
    from evorobo.stats.summary import summarise
else:
    __getattr__, __dir__ = lazy(__name__, _NAMES)
