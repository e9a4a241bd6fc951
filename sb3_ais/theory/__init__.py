"""The paper's theory, runnable: exact DP on known models, AIS diagnostics and the approximation bounds."""

from sb3_ais.theory.bounds import ais_bound, mmd_bound, tv_bound, wasserstein_bound
from sb3_ais.theory.diagnostics import AISDiagnosticsCallback, estimate_ais_constants

__all__ = ["AISDiagnosticsCallback", "ais_bound", "estimate_ais_constants", "mmd_bound", "tv_bound", "wasserstein_bound"]
