"""Result dicts whose old field names still answer for one release, with a DeprecationWarning."""

import warnings

# Old field name → the unit-suffixed name that replaces it.
RENAMED = {
    "max_translation_deviation": "max_translation_deviation_m",
    "max_rotation_deviation": "max_rotation_deviation_rad",
}


class Result(dict):
    """A plan's result: a plain dict, but reading an old field name warns and names the new one."""

    def __getitem__(self, key):
        _warn_if_renamed(key)
        return super().__getitem__(key)

    def get(self, key, default=None):
        _warn_if_renamed(key)
        return super().get(key, default)

    def __reduce__(self):
        return (Result, (dict(self),))


def _warn_if_renamed(key):
    new = RENAMED.get(key)
    if new is not None:
        warnings.warn(
            f"result field {key!r} is deprecated and goes in the next release: read {new!r}",
            DeprecationWarning,
            stacklevel=3,
        )
