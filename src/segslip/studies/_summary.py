"""summary.md of ``segslip paper``: the answer in a designer's words on the first screen,
the long tables under headings after it (docs/model.md "The paper's headline, as a
target")."""

from __future__ import annotations

from ._front import front_lines
from ._robustness import robustness_lines
from ._words import WORDS

AXIS_WORDS = {"segment_ratio": "thigh/shank", "knee_angle": "knee angle", "p1": "thigh attachment",
              "p2": "shank attachment"}
OPTION_NAMES = ("omega_at", "omega_units", "weights", "damping", "normalization")


def _fmt(value, digits: int = 4) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def _where(point: dict | None) -> str:
    if not point:
        return "nowhere (no gait)"
    if "segment_ratio" in point:
        return f"lambda = {point['segment_ratio']:.3g}, phi0 = {point['knee_angle']:.3g} deg"
    return ", ".join(f"{k} = {v:.3g}" for k, v in point.items())


def _in_words(combo: dict) -> str:
    return "; ".join(WORDS[name][combo[name]] for name in OPTION_NAMES)


def plane_title(name: str, gait: dict) -> str:
    """The suptitle of a plane's figure, in words."""
    what = {"linear_lambda_phi0": "Linear knee spring from 0.3 of the thigh to 0.6 of the shank",
            "linear_p1_p2": "Linear knee spring, equal segments (lambda = 1), rest knee angle 110 deg",
            "rotational_lambda_phi0": "Rotational knee spring"}[name]
    return (f"{what}; gait r = {gait['stiffness']:g}, apex speed {gait['speed']:g}, apex height "
            f"{gait['height']:g}, damping ratio {gait['damping_ratio']:g}\n{MAP_DEFINITIONS}")


#: the second line of a plane's map title: what its mobility and PI panels are (a loads
#: figure of the same plane shows neither, so its title leaves this line out)
MAP_DEFINITIONS = ("mobility at the deepest compression per squared half reach; PI = e*/min e* - omega/max omega "
                   "over the plane (least is best)")


def loads_title(map_title: str) -> str:
    """The loads figure's title from its plane's map title: the plane and the gait, and
    what the panels show."""
    plane = map_title.replace(f"\n{MAP_DEFINITIONS}", "")
    return (f"Internal loads of each design's passive gait: {plane}\npeak knee torque [m g l0] and peak axial "
            "forces of thigh and shank [m g] over the stance; circle: the recommended design")


def headline_sentence(combos: list[dict], default_options: dict) -> tuple[str, list[str]]:
    """Whether "equal segments, about 110 deg" emerges, in how many of the option
    combinations, and the default optimum's coordinates."""
    linear = [c for c in combos if c["plane"] == "linear_lambda_phi0"]
    emerged = [_in_words(c) for c in linear if c["emerges"]]
    default = next(c for c in linear if all(c[k] == v for k, v in default_options.items()))
    at = _where(default["optimum"])
    if not emerged:
        return (f"'Equal segments, about 110 deg' does not emerge for the linear knee leg under any of the "
                f"{len(linear)} option combinations; under the default options the optimum lies at {at}.", emerged)
    note = "including" if default["emerges"] else "but not"
    return (f"'Equal segments, about 110 deg' (lambda in [0.9, 1.1], phi0 in [100, 120] deg) emerges for the linear "
            f"knee leg under {len(emerged)} of {len(linear)} option combinations, {note} the defaults (default "
            f"optimum at {at}).", emerged)


def one_change(combos: list[dict], default_options: dict) -> list[tuple[str, str, dict]]:
    """Each combination that differs from the defaults in exactly one choice, on the
    linear lambda x phi0 plane: (option, value, combo)."""
    out = []
    for combo in combos:
        if combo["plane"] != "linear_lambda_phi0":
            continue
        changed = [name for name in OPTION_NAMES if combo[name] != default_options[name]]
        if len(changed) == 1:
            out.append((changed[0], combo[changed[0]], combo))
    return out


def _holds_fails(s: dict) -> str:
    changes = one_change(s["optima"], s["default_options"])
    default = next(c for c in s["optima"] if c["plane"] == "linear_lambda_phi0"
                   and all(c[k] == v for k, v in s["default_options"].items()))
    holds = [WORDS[name][value] for name, value, combo in changes if combo["emerges"]]
    fails = [f"{WORDS[name][value]} ({_where(combo['optimum'])})" for name, value, combo in changes
             if not combo["emerges"]]
    start = ("It holds under the defaults (" + _in_words(default) + ")" if default["emerges"]
             else "It does not hold under the defaults (" + _in_words(default) + ")")
    also = (", and still when only this changes: " + "; ".join(holds)) if holds else ""
    return (f"{start}{also}. It fails when one choice changes to: " + "; ".join(fails) + "."
            if fails else f"{start}{also}.")


def _thousands(value: float) -> str:
    """A whole number with a space between thousands (50 254), as the tutorial writes them."""
    return f"{value:,.0f}".replace(",", " ")


def _front_words(s: dict) -> str:
    """The first screen's words on the trade-off front: its size and the PI cell's place."""
    front = s.get("front") or {}
    if not front.get("size"):
        return ""
    rec = front.get("recommended") or {}
    place = "on" if rec.get("on_front") else "off"
    return (f" The index's best grid cell is {place} the trade-off front: {front['size']} of the plane's "
            f"{front['admissible']} designs trade e*, mobility and knee torque with no design better in all three "
            "(Trade-off front, below).")


def _first_screen(s: dict) -> list[str]:
    """The answer a designer reads first, in at most 8 lines of words: which leg to
    build (in the model's units and in SI for the tutorial's 20 kg robot), why, how
    stable it is and what it costs."""
    rec = s.get("recommendation") or {}
    best = s["default_optimum"]["linear_lambda_phi0"]
    point = rec.get("point") or best["optimum"]
    p1, p2 = s["attachment_lambda_phi0_plane"]
    spread = next(c for c in s["facts"]["cost_spread"] if c["plane"] == "linear_lambda_phi0"
                  and c["damping"] == s["default_options"]["damping"]
                  and c["normalization"] == s["default_options"]["normalization"])
    lines = [f"**Build:** a linear-knee leg with the thigh {point['segment_ratio']:.3g} times the shank "
             f"(lambda = {point['segment_ratio']:.4g}), rest knee angle {point['knee_angle']:.4g} deg, and the "
             f"knee spring from {p1:g} of the thigh to {p2:g} of the shank, measured from the knee "
             f"({rec.get('which', 'PI optimum')} under the default choices)."]
    si, robot = rec.get("si") or {}, rec.get("robot") or {}
    if si:
        lines.append(f"**In SI** for a {robot['mass']:g} kg robot with a {robot['leg_length']:g} m leg of "
                     f"{robot['leg_stiffness']:g} N/m (r = 20) running at {rec['speed_mps']:.3g} m/s with a "
                     f"{rec['height_m']:.3g} m apex: thigh {si['thigh_mm']:.0f} mm, shank {si['shank_mm']:.0f} mm, "
                     f"spring ends {si['spring_thigh_end_mm']:.0f} mm and {si['spring_shank_end_mm']:.0f} mm from the "
                     f"knee, knee spring {_thousands(si['knee_spring_n_per_m'])} N/m.")
    base = s.get("straight_baseline") or {}
    straight = ""
    if base.get("cost_of_locomotion") is not None and best["cost_of_locomotion"]:
        ratio = base["cost_of_locomotion"] / best["cost_of_locomotion"] - 1.0
        straight = (f" A straight spring leg at the same gait has e* = {_fmt(base['cost_of_locomotion'])}, "
                    f"{abs(100 * ratio):.2g} % {'below' if ratio < 0 else 'above'} it.")
    lines.append(f"**Why:** e* spans {_fmt(spread['min'])} to {_fmt(spread['max'])}, only "
                 f"{100 * spread['relative_spread']:.2g} % over the plane, so the mobility (the leg's reach while "
                 f"compressed) decides: this leg keeps the most of it for its cost (PI = "
                 f"{_fmt(rec.get('performance_index', best['performance_index']))}, normalised over "
                 f"{rec.get('normalised_over', 'the plane')}; least is best).{straight}{_front_words(s)}")
    if rec.get("eigenvalue") is not None:
        margin = 1.0 - abs(rec["eigenvalue"])
        lines.append(f"**Stability:** its gait has eigenvalue {rec['eigenvalue']:.4f}, "
                     + (f"self-stable with a margin of {margin:.3g} (|eigenvalue| < 1): it runs without control, "
                        "barely; check it at the speeds and heights the robot will run."
                        if rec["stable"] else "not self-stable: it needs control to keep running."))
    if rec.get("mean_power_w") is not None:
        passive = s.get("passive_check") or {}
        over = (f" The passive estimate overstates what the motors pay ({passive.get('actuator', 'hip_torque')}) by "
                f"{abs(100 * passive['relative_error']):.2g} % (Passive premise, below)."
                if passive.get("relative_error") is not None else "")
        lines.append(f"**Cost:** e* = {_fmt(rec['cost_of_locomotion'])}: {rec['mean_power_w']:.1f} W on average and "
                     f"{rec['energy_per_stride_j']:.1f} J lost per stride for that robot, with a peak knee torque of "
                     f"{rec['peak_knee_torque_nm']:.0f} N m.{over}")
    motors = _motors_line(s)
    if motors:
        lines.append(motors)
    robust = s.get("robustness") or {}
    if (robust.get("recommended") or {}).get("max_step_down") is not None:
        rec_r, straight_r = robust["recommended"], robust["straight"]
        answer = (robust["verdict"].get("linear-knee") or {}).get("overall", "undecided")
        lines.append(f"**Robustness:** it survives a step down of {rec_r['max_step_down']:.2g} and up of "
                     f"{rec_r['max_step_up']:.2g} leg lengths without control (the straight leg "
                     f"{straight_r['max_step_down']:.2g} and {straight_r['max_step_up']:.2g}); \"segmented legs are "
                     f"more robust\" {_CLAIM_WORDS.get(answer, answer)} for the linear knee in this model "
                     "(Robustness, below).")
    lines.append(f"**The paper's headline:** {s['headline']}")
    return lines


def _motors_line(s: dict) -> str:
    """Which actuator is cheapest for the recommended leg, by how much, and whether the
    recommended leg changes when ranked by what its motors pay (the coarse map)."""
    passive = s.get("passive_check") or {}
    rows = {name: row for name, row in (passive.get("actuators") or {}).items() if row.get("actuated_cost")}
    if not rows:
        return ""
    order = sorted(rows, key=lambda name: rows[name]["actuated_cost"])
    cheapest = order[0]
    others = ", ".join(f"{name} {_fmt(rows[name]['actuated_cost'])} "
                       f"(+{100 * (rows[name]['actuated_cost'] / rows[cheapest]['actuated_cost'] - 1):.2g} %)"
                       for name in order[1:])
    m = (s.get("passive_map") or {}).get("actuators") or {}
    moved = [name for name, row in m.items() if row.get("best_pi") is not None and not row["pi_answer_survives"]]
    grid = (s.get("passive_map") or {}).get("grid", "coarse")
    verdict = ("the recommended leg does not change: PI ranked by each actuator's cost picks the passive ranking's "
               f"cell of the {grid} map" if not moved else
               "the recommended leg moves when ranked by what " + ", ".join(moved) + " pays: "
               + "; ".join(f"{name} picks {_where(m[name]['best_pi'])}" for name in moved)
               + f" on the {grid} map (the passive ranking: {_where(s['passive_map']['best_cells']['passive_pi'])})")
    stable = [name for name in order if rows[name].get("stable")]
    steady = (f" Open loop, the actuated gait is stable with {', '.join(stable)} only (spectral radius of its 2-D "
              "return map < 1)." if stable else " Open loop, no actuator's gait is stable here: it needs control.")
    return (f"**What the motors pay:** for this leg the cheapest actuator is {cheapest}, actuated cost "
            f"{_fmt(rows[cheapest]['actuated_cost'])} (positive work per distance, no energy recovered), against "
            f"{others}; {verdict} (fig_passive_premise).{steady}")
_CLAIM_WORDS = {"holds": "holds", "does not hold": "does not hold", "mixed": "holds only in part",
                "undecided": "cannot be decided"}


def _caveats(s: dict) -> list[str]:
    """What a designer should check or change, one bullet each."""
    lines = []
    cost_only = s["cost_only_optimum"]["linear_lambda_phi0"]
    lines.append(f"- **Lowest e* alone** (mobility weight 0) is {_where(cost_only['optimum'])}, e* = "
                 f"{_fmt(cost_only['cost_of_locomotion'])}"
                 + (f", at the edge of the swept {' and '.join(AXIS_WORDS.get(a, a) for a in cost_only['on_boundary'])}"
                    if cost_only["on_boundary"] else "")
                 + ": build it only if reach does not matter, and widen the grid first.")
    base = s["straight_baseline"]
    if base and base.get("cost_of_locomotion") is not None:
        lines.append(f"- **Straight-leg baseline:** a straight spring leg (r = {base['leg']['stiffness']:g}, damping "
                     f"ratio {base['leg']['damping_ratio']:g}) at the same gait has e* = "
                     f"{_fmt(base['cost_of_locomotion'])}: the knee buys mobility, not economy.")
    diagonal = s["facts"].get("p1_p2_diagonal") or {}
    if diagonal.get("cells"):
        eig = (base or {}).get("eigenvalue")
        stable_here = eig is not None and abs(eig) < 1.0
        rec = s.get("recommendation") or {}
        placement = f"{s['attachment_lambda_phi0_plane'][0]:g}/{s['attachment_lambda_phi0_plane'][1]:g}"
        lines.append(f"- **Spring placement:** with p1 = p2 the knee leg is a straight spring: the least e* of the "
                     f"placement plane ({_fmt(diagonal['min'])}) ties along that diagonal ({diagonal['cells']} cells), "
                     "so it names no placement"
                     + ("" if eig is None else f", and that spring's gait is {'' if stable_here else 'not '}"
                        f"self-stable here (eigenvalue {eig:.4f})")
                     + (f"; the recommended {placement} placement is (eigenvalue {rec['eigenvalue']:.4f}): keep "
                        "p1 != p2." if rec.get("stable") and not stable_here else "."))
    lines.append(f"- **The paper's headline:** {s['headline']} {_holds_fails(s)}")
    lines.append(_stability_line(s))
    lines.append(_passive_line(s))
    lines.append(_loads_line(s))
    lines.append(_r_line(s))
    lines.append(_pi_line(s))
    return lines


def _loads_line(s: dict) -> str:
    """The internal loads at the recommended design's cell and over the plane
    (docs/model.md "Internal forces")."""
    loads = s.get("internal_loads")
    if not loads:
        return "- **Internal loads:** not computed."
    at, ranges = loads["at_grid_optimum"], loads["range"]
    torque = ranges["peak_knee_torque"]
    return (f"- **Internal loads** (peak over the stance, passive gait; fig_linear_lambda_phi0_loads): at the "
            f"recommended design's grid cell ({_where(loads['grid_optimum'])}) the knee carries "
            f"{_fmt(at['peak_knee_torque'])} m g l0 of torque, the thigh {_fmt(at['peak_thigh_axial'])} m g and the "
            f"shank {_fmt(at['peak_shank_axial'])} m g along their axes; over the plane the peak knee torque spans "
            f"{_fmt(torque[0])} to {_fmt(torque[1])} m g l0, largest where the knee is most folded "
            "(`segslip loads` tabulates the growth towards 0 and 180 deg).")


def _eigen_words(row: dict) -> str:
    if row.get("eigenvalue") is None:
        return "no gait"
    return (f"eigenvalue {row['eigenvalue']:.4f}, "
            + ("self-stable" if row["stable"] else "not self-stable: it falls without control"))


def _stability_line(s: dict) -> str:
    """The recommended design's stability, and the best self-stable design beside it."""
    stability = s.get("stability")
    if not stability:
        return "- **Self-stable?** not checked."
    free, stable = stability["unconstrained"], stability["stable"]
    text = f"- **Self-stable?** The recommended design's gait has {_eigen_words(free)} (|eigenvalue| < 1 is stable)"
    if not stable.get("optimum"):
        return text + "; no design on this plane is self-stable."
    if free.get("stable") and stable["optimum"] == free["optimum"]:
        return text + ", so it is also the best self-stable design."
    return (text + f"; ranking only self-stable designs (PI normalised over the {stability['stable_cells']} "
            f"self-stable cells of {stability['cells']}) gives {_where(stable['optimum'])} ({_eigen_words(stable)}, "
            f"e* = {_fmt(stable['cost_of_locomotion'])}).")


def _r_line(s: dict) -> str:
    """How the optimum moves with r (eq. 8) and the spring placement (sensitivity rows)."""
    rows = {(r["varied"], r["value"]): r for r in s["sensitivity"]}
    moved = [f"r = {_fmt(value)}: {_where(r['optimum'])}" for (varied, value), r in sorted(rows.items(), key=_key)
             if varied == "stiffness"]
    placed = [f"p1 = {_fmt(value) if varied == 'p1' else _fmt(s['attachment_lambda_phi0_plane'][0])}, p2 = "
              f"{_fmt(value) if varied == 'p2' else _fmt(s['attachment_lambda_phi0_plane'][1])}: {_where(r['optimum'])}"
              for (varied, value), r in sorted(rows.items(), key=_key) if varied in ("p1", "p2")]
    if not moved and not placed:
        return "- **Leg stiffness and spring placement:** not varied."
    return (f"- **Leg stiffness r (eq. 8) and spring placement:** at r = {_fmt(s['default_gait']['stiffness'])} the "
            f"optimum is {_where(s['default_optimum']['linear_lambda_phi0']['optimum'])}; "
            + "; ".join(moved + placed) + " (sensitivity table below).")


def _key(item):
    (varied, value), _row = item
    return (varied, value if value is not None else 0.0)


def _passive_line(s: dict) -> str:
    passive = s.get("passive_check")
    if not passive or passive.get("relative_error") is None:
        reason = passive.get("reason") if passive else "not run"
        return f"- **Passive premise:** not checked ({reason})."
    verb = "overstates" if passive["relative_error"] > 0 else "understates"
    straight = s.get("passive_check_straight") or {}
    beside = (f" (the straight leg's by {abs(100 * straight['relative_error']):.2g} %)"
              if straight.get("relative_error") is not None else "")
    return (f"- **Passive premise:** at the default damping ratio {passive['damping_ratio']:g} the passive estimate "
            f"e* = {_fmt(passive['passive_cost'])} of this design {verb} the cost of the actuated lossy gait "
            f"({_fmt(passive['actuated_cost'])}) by {abs(100 * passive['relative_error']):.2g} %{beside} "
            "(segslip.cost.passive_check, actuator " + str(passive.get("actuator", "hip_torque")) + "); every map here "
            "ranks designs by the passive e*." + _survives(s))


def _survives(s: dict) -> str:
    """The coarse map's verdict: the error's range and whether the best cell moves, for
    the default actuator, then the range for each actuator."""
    m = s.get("passive_map")
    if not m or m.get("relative_error_min") is None:
        return ""
    each = "; ".join(f"{name} {100 * row['relative_error_min']:.3g} % to {100 * row['relative_error_max']:.3g} %"
                     for name, row in (m.get("actuators") or {}).items() if row.get("relative_error_min") is not None)
    best = m["best_cells"]
    verdict = ("the design answer survives: PI with the actuated cost picks the same cell"
               if m["pi_answer_survives"] else
               f"the design answer moves: PI with the actuated cost picks {_where(best['actuated_pi'])} instead")
    return (f" Over a coarse {m['grid']} map the error lies between {100 * m['relative_error_min']:.3g} % and "
            f"{100 * m['relative_error_max']:.3g} %, and {verdict} ({_where(best['passive_pi'])} with the passive "
            f"cost; fig_passive_premise). By actuator: {each}.")


def _pi_line(s: dict) -> str:
    sizes = s["grid_sizes"]
    return ("- **One PI per optimum:** eq. 19 divides by the plane's own least e* and largest mobility, so a PI "
            f"belongs to its grid. `segslip optimize specs/linear_lambda_phi0.toml` (this {sizes['lambda']} x "
            f"{sizes['phi0']} grid) returns this optimum and PI; a spec with another grid (such as "
            "examples/paper_lambda_phi.toml, 40 lambda values) gives a slightly different PI for the same design, "
            f"and the varied rows of the sensitivity table use a {sizes['sensitivity_lambda']} x "
            f"{sizes['sensitivity_phi0']} grid.")


def _gait_line(s: dict) -> str:
    g = s["default_gait"]
    return (f"Gait: r = {g['stiffness']:g}, apex speed {g['speed']:g} sqrt(g l0), apex height {g['height']:g} l0, damping "
            f"ratio {g['damping_ratio']:g}, ground stiffness ratio {g['ground_stiffness_ratio']:g}, ground damping "
            f"ratio {g['ground_damping_ratio']:g} (energy stored in the ground at liftoff {g['ground_storage']}). "
            f"Grid: {s['grid']}; {s['fixed_points']} fixed points in {s['seconds']} s on {s['workers']} workers "
            f"(segslip {s.get('segslip_version')}).")


def _why(s: dict) -> str:
    """What decides the default optimum, in numbers (docs/model.md 'What an independent check found')."""
    spreads = {(c["plane"], c["damping"], c["normalization"]): c["relative_spread"] for c in s["facts"]["cost_spread"]}
    reflected = spreads.get(("linear_lambda_phi0", "reflected", "touchdown"))
    knee = spreads.get(("linear_lambda_phi0", "knee", "touchdown"))
    knee_optimum = next((c["optimum"] for c in s["optima"] if c["plane"] == "linear_lambda_phi0"
                         and c["damping"] == "knee" and all(c[k] == s["default_options"][k] for k in
                                                            ("omega_at", "omega_units", "weights", "normalization"))),
                        None)
    return (f"Why: with the damper sized from the leg's stiffness e* varies by only "
            f"{_fmt(100 * reflected, 3) if reflected is not None else '-'} % over the linear leg's lambda x phi0 "
            "plane, so the mobility term (and its normalisation: reach units put its maximum at equal segments, "
            "leg-length units push the optimum to the most folded knee, the literal + weights to the grid corner of "
            f"least mobility) decides where the optimum lands; sizing the damper on the knee spring changes e* by "
            f"{_fmt(100 * knee, 3) if knee is not None else '-'} % over the same plane and moves the optimum to "
            f"{_where(knee_optimum)}.")


def _point_text(point: dict) -> str:
    return ", ".join(f"{k} = {_fmt(v)}" for k, v in point.items()) or "none"


def _default_table(s: dict) -> list[str]:
    lines = ["| plane | optimum | what | PI (over the plane's cells) | e* | omega | eigenvalue | on edge | ties |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for plane, d in s["default_optimum"].items():
        c = s["cost_only_optimum"][plane]
        for row, what, index in ((d, "PI optimum", _fmt(d["performance_index"])), (c, "least e* (w_omega = 0)", "-")):
            lines.append(f"| {plane} | {_point_text(row['optimum'])} | {what} | {index} | "
                         f"{_fmt(row['cost_of_locomotion'])} | {_fmt(row['mobility'])} | {_fmt(row.get('eigenvalue'))} | "
                         f"{', '.join(row['on_boundary']) or '-'} | {_ties_text(row.get('ties'))} |")
    base = s["straight_baseline"]
    lines.append(f"| straight leg (baseline) | touchdown angle {_fmt(base.get('touchdown_angle_deg'))} deg | same gait | "
                 f"- | {_fmt(base.get('cost_of_locomotion'))} | - | {_fmt(base.get('eigenvalue'))} | - | - |")
    return lines


def _facts(s: dict) -> list[str]:
    f = s["facts"]
    pe = f["p1_equals_p2"]
    lines = [f"- p1 = p2 = 0.5 (lambda x phi0, 5 x 5): e* from {_fmt(pe['min'], 10)} to {_fmt(pe['max'], 10)} "
             f"(relative spread {_fmt(pe['relative_spread'], 3)}): with p1 = p2 the dynamics do not depend on "
             "lambda and phi0."]
    dg = f.get("p1_p2_diagonal") or {}
    if dg.get("cells"):
        lines.append(f"- p1 x p2 plane: e* is least along the diagonal p1 = p2, where the leg is a linear spring "
                     f"(docs/model.md identity); its {dg['cells']} diagonal cells tie to a relative spread of "
                     f"{_fmt(dg['relative_spread'], 3)} (diagonal minimum / plane minimum = "
                     f"{_fmt(dg['diagonal_min_over_plane_min'], 12)}), so the p1 x p2 'optimum' is any p1 = p2, "
                     "not one placement.")
    for c in f["cost_spread"]:
        lines.append(f"- e* over {c['plane']} (damping {c['damping']}, normalization {c['normalization']}): "
                     f"{_fmt(c['min'])} to {_fmt(c['max'])}, spread {_fmt(c['relative_spread'], 3)} "
                     f"over {c['ok_points']} gaits.")
    rs = f["rotational_symmetry"]
    lines.append(f"- rotational leg, e*(lambda) vs e*(1/lambda): largest relative difference "
                 f"{_fmt(rs['max_relative_difference_e_star_lambda_vs_1_over_lambda'], 3)} over "
                 f"{rs['points_compared']} points (the leg is symmetric under lambda -> 1/lambda).")
    return lines


def _option_table(s: dict) -> list[str]:
    lines = ["| plane | damping | normalization | omega_at | omega_units | weights | grid | optimum | PI | e* | omega | "
             "on edge | failed cells |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in s["optima"]:
        failed = sum(n for k, n in c["status_counts"].items() if k != "ok")
        lines.append(f"| {c['plane']} | {c['damping']} | {c['normalization']} | {c['omega_at']} | "
                     f"{c['omega_units']} | {c['weights']} | {c.get('grid', '-')} | {_point_text(c['optimum'])} | "
                     f"{_fmt(c['performance_index'])} | {_fmt(c['cost_of_locomotion'])} | {_fmt(c['mobility'])} | "
                     f"{', '.join(c['on_boundary']) or '-'} | {failed} |")
    return lines


VARIED_WORDS = {"default": "default", "speed": "apex speed", "height": "apex height",
                "damping_ratio": "damping ratio", "ground_stiffness_ratio": "ground stiffness ratio",
                "stiffness": "r (leg stiffness, eq. 8)", "p1": "p1 (spring end on the thigh)",
                "p2": "p2 (spring end on the shank)"}


def _sensitivity_table(s: dict) -> list[str]:
    lines = ["| varied | value | grid | lambda | phi0 [deg] | PI (over its grid) | e* | omega | e* spread | on edge |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in s["sensitivity"]:
        o = r["optimum"]
        lines.append(f"| {VARIED_WORDS.get(r['varied'], r['varied'])} | {_fmt(r['value'])} | {r['grid']} | "
                     f"{_fmt(o.get('segment_ratio'))} | "
                     f"{_fmt(o.get('knee_angle'))} | {_fmt(r['performance_index'])} | "
                     f"{_fmt(r['cost_of_locomotion'])} | {_fmt(r['mobility'])} | {_fmt(r['cost_spread'], 3)} | "
                     f"{', '.join(r['on_boundary']) or '-'} |")
    return lines


def _stability_table(s: dict) -> list[str]:
    stability = s.get("stability")
    if not stability:
        return ["Not checked."]
    lines = [f"A gait is self-stable when its return map's eigenvalue has |eigenvalue| < 1 (docs/model.md \"Return map "
             f"and fixed points\"); {stability['stable_cells']} of the plane's {stability['cells']} grid cells are. "
             f"Route: {stability['route']}.", "",
             "The two PIs are not comparable: eq. 19 divides by the least e* and the largest mobility of the cells "
             "it ranks, which are all the plane's cells for the first and only the self-stable ones for the second; "
             "compare the designs by e* and omega.", "",
             "| optimum | lambda | phi0 [deg] | PI | PI normalised over | e* | omega | eigenvalue | stable | ties |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for what in ("unconstrained", "stable"):
        r = stability[what]
        o = r.get("optimum") or {}
        over = (f"all {stability['cells']} cells" if what == "unconstrained"
                else f"the {stability['stable_cells']} self-stable cells")
        lines.append(f"| {'PI optimum' if what == 'unconstrained' else 'self-stable PI optimum'} | "
                     f"{_fmt(o.get('segment_ratio'))} | {_fmt(o.get('knee_angle'))} | {_fmt(r.get('performance_index'))} | "
                     f"{over} | "
                     f"{_fmt(r.get('cost_of_locomotion'))} | {_fmt(r.get('mobility'))} | "
                     f"{_fmt(r.get('eigenvalue'), 6)} | {'yes' if r.get('stable') else 'no'} | "
                     f"{_ties_text(r.get('ties'))} |")
    return lines


def _ties_text(ties) -> str:
    return (ties or {}).get("description") or "-"


def _passive_table(s: dict) -> list[str]:
    """The coarse map as a matrix: rows lambda, columns phi0, the passive estimate's error in %."""
    m = s.get("passive_map")
    if not m:
        return ["Not checked."]
    lambdas = sorted({c["segment_ratio"] for c in m["cells"]})
    angles = sorted({c["knee_angle"] for c in m["cells"]})
    error = {(c["segment_ratio"], c["knee_angle"]): c["relative_error"] for c in m["cells"]}
    best = m["best_cells"]
    lines = [f"segslip.cost.passive_check at every cell of a {m['grid']} lambda x phi0 map (linear knee, the plane's "
             f"spring placement, default gait): the passive estimate's error (passive e* / actuated e* - 1) in %. PI "
             f"(eq. 19, over these cells, mobility {m['mobility']}) picks {_where(best['passive_pi'])} with the passive "
             f"cost and {_where(best['actuated_pi'])} with the actuated cost; the least e* lies at "
             f"{_where(best['passive_cost'])} (passive) and {_where(best['actuated_cost'])} (actuated).", "",
             "| lambda \\ phi0 [deg] | " + " | ".join(f"{a:.4g}" for a in angles) + " |",
             "| --- | " + " | ".join("---" for _ in angles) + " |"]
    for lam in lambdas:
        cells = [error.get((lam, a)) for a in angles]
        lines.append(f"| {lam:.3g} | " + " | ".join("-" if e is None else f"{100 * e:.2f}" for e in cells) + " |")
    each = m.get("actuators") or {}
    if each:
        lines += ["", f"Each actuator over the same cells (the table above is {m.get('actuator', 'hip_torque')}'s): "
                  "the passive estimate's error, and the best cells when designs are ranked by what its motors "
                  "pay (docs/model.md \"Actuated gait\").", "",
                  "| actuator | error min [%] | median [%] | max [%] | least actuated cost | PI best cell | "
                  "same as passive PI | least-cost cell |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for name, row in each.items():
            if row.get("relative_error_min") is None:
                lines.append(f"| {name} | - | - | - | - | - | - | - |")
                continue
            lines.append(f"| {name} | {100 * row['relative_error_min']:.3g} | {100 * row['relative_error_median']:.3g} "
                         f"| {100 * row['relative_error_max']:.3g} | {_fmt(row['cost_min'])} | {_where(row['best_pi'])} "
                         f"| {'yes' if row['pi_answer_survives'] else 'no'} | {_where(row['best_cost'])} |")
    return lines


FILES = [
    "- `fig_passive_premise` (.png, .pdf): for each actuator (columns), the passive estimate's error against what "
    "the motors pay on the coarse map (top), and PI ranked by that cost (bottom; star = its best cell, circle = "
    "the passive PI's best cell).",
    "- `fig_linear_lambda_phi0`, `fig_linear_p1_p2`, `fig_rotational_lambda_phi0` (.png, .pdf): e*, omega and PI "
    "maps under the default options; star = best cell of that map (dots and the word 'ties' where several cells "
    "are equal to rounding), circle = refined PI optimum (PI map only); grey = no gait (count and reasons in the "
    "legend); a nearly flat map's colour bar gives its range and spread.",
    "- `fig_linear_cost_by_option` (.png, .pdf): e* over lambda x phi0 under the four damping x normalisation "
    "options, one colour scale.",
    "- `fig_robustness` (.png, .pdf): the largest step down and up survived for 50 strides and the viability "
    "measure over both knee legs' lambda x phi0 planes (coarse grid); star = most robust cell, "
    "white bar = the straight leg, circle = the recommended design.",
    "- `fig_front` (.png, .pdf): the trade-off front of the linear-knee lambda x phi0 plane: e*, mobility and peak "
    "knee torque in pairs and in 3-D; grey = the other designs with a gait, star = best PI cell, dashed = the "
    "straight leg's e*.",
    "- `stores/*.zarr`: the default-option sweeps (xarray/Zarr; `segslip plot sweep STORE VAR`); `specs/*.toml`: "
    "their specs (`segslip optimize specs/linear_lambda_phi0.toml` reproduces the optimum and its PI).",
    "- `summary.json`: everything above as data; `paper-manifest.json`: every output file.",
]


def markdown(s: dict) -> str:
    """summary.md: the answer on the first screen, then the tables under headings."""
    lines = ["# segslip paper: which knee leg runs best (Fig. 2 analogues)", ""] + _first_screen(s)
    lines += ["", "## Default options", ""] + _default_table(s) + ["", _gait_line(s)]
    lines += ["", "## Caveats and what to check", ""] + _caveats(s)
    lines += ["", "## Headline and why", "", s["headline"], "", _why(s), "",
              "PI = w_omega omega/max(omega) + w_e e*/min(e*) over each plane (eq. 19), least is best; 'signed' weights "
              "are w_e = +1, w_omega = -1 (mobility rewarded, the default), 'literal' the paper's printed + form "
              "(w_e = w_omega = +1, which rewards singular legs). The optimum is the best grid cell refined by "
              "bounded Nelder-Mead (scipy) with the grid's normalisers. An optimum 'on edge' sits on the grid's "
              "boundary."]
    lines += ["", "## What decides the optimum (docs/model.md 'What an independent check found')", ""] + _facts(s)
    lines += ["", "## Optimum under every option combination", "",
              "The default dynamics options' planes are the stored ones above; the other dynamics options' planes "
              "are swept on the coarser grid of the 'grid' column (it starts each refinement and normalises its PI; "
              "the refined optima move by about 0.1 %).", ""] + _option_table(s)
    lines += ["", "## Sensitivity of the default optimum (linear knee, lambda x phi0, default options)", "",
              "The default row is the plane's own optimum (same grid and PI as above); each varied row is its own "
              "sweep on the coarser grid, its PI normalised over that grid.", ""] + _sensitivity_table(s)
    lines += ["", "## Self-stable optimum (linear knee, lambda x phi0, default options)", ""] + _stability_table(s)
    lines += ["", "## The passive premise on a coarse map", ""] + _passive_table(s)
    lines += ["", "## Robustness: are segmented legs more robust? (Rummel & Seyfarth 2008)", ""] + \
        robustness_lines(s.get("robustness"))
    lines += ["", "## The trade-off front: cost, mobility and knee torque (linear knee, lambda x phi0)", ""] + \
        front_lines(s.get("front"))
    lines += ["", "## Files", ""] + FILES + [""]
    return "\n".join(lines)
