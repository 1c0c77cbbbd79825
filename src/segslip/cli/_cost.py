"""CLI commands of segslip.cost (registered on the main app by ``segslip.cli``)."""


from typing import Annotated

import typer


def _floats(name: str, text: str) -> list[float]:
    from ._app import fail

    try:
        values = [float(item) for item in text.split(",") if item.strip()]
    except ValueError:
        fail(f"{name} must be a comma-separated list of numbers, got {text!r}")
    if not values:
        fail(f"{name} must list at least one number, got {text!r}")
    return values


def register(app: typer.Typer) -> None:
    """Add this module's commands to the app."""
    from ._app import (GroundZetaOpt, JsonOpt, KneeAngleOpt, LegKind, LegOpt, Normalization, NormalizationOpt,
                      P1Opt, P2Opt, RatioOpt, StiffnessOpt)

    @app.command("check-passive")
    def check_passive_command(
        leg: LegOpt = LegKind.straight,
        stiffness: StiffnessOpt = 20.0,
        ratio: RatioOpt = 1.0,
        knee_angle: KneeAngleOpt = 110.0,
        p1: P1Opt = 0.5,
        p2: P2Opt = 0.5,
        normalization: NormalizationOpt = Normalization.touchdown,
        zetas: Annotated[str, typer.Option("--zetas", help="Leg damping ratios, comma-separated.")] = "0.02,0.05,0.1,0.2",
        ground_ratios: Annotated[str, typer.Option("--ground-stiffness-ratios",
                                                   help="Ground stiffness ratios rg/r, comma-separated.")] = "20,100,1000",
        ground_zeta: GroundZetaOpt = 0.5,
        height: Annotated[float, typer.Option("--height", help="Apex height [l0], > 0.")] = 1.05,
        speed: Annotated[float, typer.Option("--speed", help="Apex forward speed [sqrt(g l0)], > 0.")] = 1.6,
        as_json: JsonOpt = False,
    ) -> None:
        """Passive estimate e* vs the actuator work per distance of the real lossy gait
        (damper and ground in the dynamics): relative error by damping ratio and ground
        stiffness."""
        import json

        from ._app import fail
        from ..cost import passive_check_table

        options = {}
        if leg is not LegKind.straight:
            options = {"segment_ratio": ratio, "knee_angle": knee_angle, "normalization": normalization.value}
            if leg is LegKind.linear_knee:
                options["attachment"] = (p1, p2)
        try:
            rows = passive_check_table(leg.value, stiffness, _floats("--zetas", zetas),
                                       _floats("--ground-stiffness-ratios", ground_ratios), ground_zeta, speed,
                                       height, **options)
        except ValueError as error:
            fail(str(error))
        if as_json:
            typer.echo(json.dumps({"rows": rows, "options": {"leg": leg.value, "stiffness": stiffness,
                                                              "ground_zeta": ground_zeta, "speed": speed,
                                                              "height": height, **options}}, indent=2))
            return
        typer.echo(f"# leg {leg.value}, r = {stiffness:g}, apex height {height:g}, speed {speed:g}, "
                   f"ground zeta {ground_zeta:g}")
        typer.echo("# relative_error = (e*_passive - e_actuated) / e_actuated")
        header = ("zeta", "rg/r", "status", "e*_passive", "e_actuated", "rel_error", "d_angle_deg")
        typer.echo("  ".join(f"{h:>12}" for h in header))

        def shown(value):
            return "-" if value is None else (f"{value:.6g}" if isinstance(value, float) else str(value))

        for row in rows:
            values = (row["zeta"], row["ground_stiffness_ratio"], row["status"], row["passive_cost"],
                      row["actuated_cost"], row["relative_error"], row["touchdown_angle_shift_deg"])
            typer.echo("  ".join(f"{shown(v):>12}" for v in values))
