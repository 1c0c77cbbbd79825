"""The settings table of docs/model.md, rendered from segslip.model.options.SETTINGS."""

from segslip.model import options


def _cell(text) -> str:
    return str(text).replace("|", "\\|")


def settings_table() -> str:
    """Markdown table of every setting: name, flag, default, unit, range, legs, meaning."""
    lines = ["| setting | CLI flag | default | unit | valid | applies to | meaning |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for s in options.SETTINGS.values():
        default = "not given" if s.default is None else f"`{s.default}`"
        legs = "all legs" if s.group != "leg" or s.legs == options.LEG_KINDS else ", ".join(s.legs)
        if s.group != "leg":
            legs = s.group
        lines.append(f"| `{s.name}` | `{s.flag}` | {default} | {_cell(s.unit) or '-'} | "
                     f"{_cell(s.range_text)} | {legs} | {_cell(s.help)} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(settings_table())
