"""Studies of whole co-simulations on Dask distributed: sweeps, Monte Carlo, designs
(``aerofmu sweep``; README.md in this folder)."""

from .runner import StudyResult, run_study
from .spec import Study, StudyError, load_study
from .table import read_study_table

__all__ = ["StudyResult", "run_study", "Study", "StudyError", "load_study", "read_study_table"]
