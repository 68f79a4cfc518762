"""Which layer gave each key of a merged config section (for error messages and --dump-config)."""


class Sources:
    """The layers of one merged section, lowest first: the defaults file, then each layer that
    gave keys of it (a cell's process.yaml, the --config file, ``--set section.key=value``).

    Keys are dotted paths from the section name to a value a layer replaced (a scalar or a
    whole list, e.g. ``plan.refine``); any other key comes from the defaults.
    """

    def __init__(self, defaults: str):
        self.layers = [defaults]
        self.given: dict[str, int] = {}  # key → index of its layer in ``layers``

    def add(self, layer: str, keys: list[str]) -> None:
        """Record that ``layer`` (the next one up) gave ``keys``."""
        self.layers.append(layer)
        self.given.update(dict.fromkeys(keys, len(self.layers) - 1))

    def source_of(self, key: str) -> str:
        """The layer that gave ``key`` (``plan.refine[0].step_deg``: the list ``plan.refine``);
        for a mapping, the highest layer that gave one of its keys."""
        key = key.split("[", 1)[0]
        hits = [i for k, i in self.given.items()
                if k == key or k.startswith(key + ".") or key.startswith(k + ".")]
        return self.layers[max(hits, default=0)]
