"""The project's one-line errors: each names the config key and what to fix."""


class ConfigError(ValueError):
    """A config value that cannot work; raised before any trial runs."""
