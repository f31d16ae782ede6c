"""The irace 3.5 scenario options the race uses, with their defaults.

The rules they set are in docs/reference-model.md, "The race".
"""

from __future__ import annotations

from dataclasses import dataclass

from maple_design.race.budget import MAX_CONFIGURATIONS


class SettingsError(ValueError):
    """An invalid scenario option; the message names the option and the allowed values."""


@dataclass(frozen=True)
class Settings:
    """Scenario options of Iterated F-race; defaults are irace 3.5's.

    Attributes:
        max_experiments: B, total target runs.
        mu: irace's mu (3.5 uses max(mu, first_test)).
        first_test: tasks before the first elimination test (multiple of each_test).
        each_test: tasks between tests.
        confidence: of the statistical tests (alpha = 1 - confidence).
        elitist: elitist racing.
        elitist_new_instances: T_new, unseen tasks that open every race from the second on.
        elitist_limit: consecutive tests without elimination that end a race (0: no limit).
        num_iterations: fixed N_iter, or None for floor(2 + log2 d) extended while budget lasts.
        min_survivors: fixed N_min, or None for floor(2 + log2 d).
        soft_restart: re-sample when near-duplicates appear.
        soft_restart_threshold: relative distance of near-duplicates, or None for 10^-digits.
        max_configurations: cap on N_j (1024).
        sample_instances: shuffle instances (each repetition, and old tasks in a race).
    """

    max_experiments: int
    mu: int = 5
    first_test: int = 5
    each_test: int = 1
    confidence: float = 0.95
    elitist: bool = True
    elitist_new_instances: int = 1
    elitist_limit: int = 2
    num_iterations: int | None = None
    min_survivors: int | None = None
    soft_restart: bool = True
    soft_restart_threshold: float | None = None
    max_configurations: int = MAX_CONFIGURATIONS
    sample_instances: bool = True

    def __post_init__(self) -> None:
        """Check every option."""
        for name in ('max_experiments', 'mu', 'first_test', 'each_test', 'max_configurations'):
            _check_count(name, getattr(self, name), minimum=1)
        for name in ('elitist_new_instances', 'elitist_limit'):
            _check_count(name, getattr(self, name), minimum=0)
        for name in ('num_iterations', 'min_survivors'):
            if getattr(self, name) is not None:
                _check_count(name, getattr(self, name), minimum=1)
        if self.first_test % self.each_test:
            raise SettingsError(f'first_test ({self.first_test}) must be a multiple of '
                                f'each_test ({self.each_test})')
        if not 0.0 < self.confidence < 1.0:
            raise SettingsError(f'confidence must be in (0, 1), got {self.confidence}')
        threshold = self.soft_restart_threshold
        if threshold is not None and not threshold >= 0.0:
            raise SettingsError(f'soft_restart_threshold must be >= 0, got {threshold}')

    @property
    def alpha(self) -> float:
        """Significance level, 1 - confidence."""
        return 1.0 - self.confidence

    def restart_threshold(self, digits: int) -> float:
        """The soft-restart threshold: the option, or irace 3.5's default 10^-digits."""
        if self.soft_restart_threshold is not None:
            return self.soft_restart_threshold
        return 10.0 ** -digits


def _check_count(name: str, value: object, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise SettingsError(f'{name} must be an integer >= {minimum}, got {value!r}')
