"""``--dump-config``: merged config sections as YAML, each value followed by the layer it comes from."""

from fpcell.config.loader import yaml_line
from fpcell.config.sources import Sources

COMMENT_COLUMN = 56  # comments line up here unless a value is longer


def dump_config(sections: dict[str, tuple[dict, Sources]]) -> str:
    """YAML of ``{name: section}`` that loads back to the same data, every value with a
    trailing ``# from <layer>`` comment (a file, ``--set section.key=value`` or the defaults)."""
    rows: list[tuple[str, str | None]] = []  # (YAML line, its source or None)
    for name, (section, sources) in sections.items():
        rows.append((f"{name}:", None))
        _rows(section, name, 1, sources, rows)
    width = min(max((len(text) for text, source in rows if source), default=0), COMMENT_COLUMN)
    return "".join(f"{text.ljust(width)}  # from {source}\n" if source else f"{text}\n" for text, source in rows)


def _rows(data: dict, where: str, depth: int, sources: Sources, rows: list) -> None:
    for key, value in data.items():
        text = f"{'  ' * depth}{yaml_line(key)}:"
        if isinstance(value, dict) and value:
            rows.append((text, None))
            _rows(value, f"{where}.{key}", depth + 1, sources, rows)
        else:
            rows.append((f"{text} {yaml_line(value)}", sources.source_of(f"{where}.{key}")))
