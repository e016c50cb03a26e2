"""The design explorer's page (reports/explorer.html): :func:`explorer_html` draws the
data :func:`psr.explorer.explorer_data` computes as one self-contained HTML page (plotly),
:func:`write_explorer` writes it."""

from __future__ import annotations

import numpy as np

#: The id of the explorer page's plot (its plotly graph div).
EXPLORER_DIV = "psr-explorer"

_EXPLORER_STATUS = {"one_piece": "one-piece workspace", "disjoint": "disjoint workspace ({pieces} pieces): discarded",
                    "no_workspace": "no workspace under the constraints", "no_home_pose": "no home pose: no workspace"}

_EXPLORER_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>psr design explorer</title>
<style>
body {{ font-family: sans-serif; margin: 1em 2em; color: #222; }}
h1 {{ font-size: 1.3em; margin-bottom: 0.2em; }}
p.note {{ font-size: 0.9em; color: #444; max-width: 70em; }}
#psr-design {{ font-size: 0.95em; border: 1px solid #ccc; border-radius: 4px; padding: 0.6em 1em; max-width: 70em; }}
#psr-design td {{ padding: 0.1em 1em 0.1em 0; vertical-align: top; }}
#psr-design td:first-child {{ color: #555; }}
</style>
</head>
<body>
<h1>psr design explorer: the 3-PSR parameter study (Talke et al. 2019, Tables II and III)</h1>
<p class="note">Each square is one design (arm length l, platform edge d, in units of the rail radius r),
coloured by its Table II score (the workspace area inside the scoring polygon, Eqs. 14 and 16) or, with the
buttons, by its Table III score (the one-piece ball-joint workspace at the best mounting angle). Crosses are
disjoint designs (discarded, as in the paper); small grey circles have no home pose or no workspace. The
paper's Table II designs are black circles, its Table III designs black diamonds; red numbers are this study's
ranks in the table shown. Hover over a design (or
click it) to see its workspace outline in the roll-pitch plane and its scores below. {grids}</p>
<script>var PSR = {data};</script>
{plot}
<div id="psr-design"></div>
</body>
</html>
"""

_EXPLORER_SCRIPT = """
(function () {
  // after the whole page is parsed: the panel of figures comes after the plot
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
  function start() {
  var gd = document.getElementById(PSR.div);
  var info = document.getElementById('psr-design');
  var T = PSR.traces;
  function num(v, digits, unit) { return v === null ? null : v.toFixed(digits) + (unit || ''); }
  function row(name, text) { return '<tr><td>' + name + '</td><td>' + text + '</td></tr>'; }
  function describe(k) {
    var o = PSR.designs[k];
    var html = '<b>l = ' + o.l + ' r, d = ' + o.d + ' r</b>: ' + PSR.status[o.status].replace('{pieces}', o.pieces);
    var t = '';
    var scored = o.status !== 'no_home_pose';
    var ii = o.rank_ii !== null ? 'rank ' + o.rank_ii : 'not ranked';
    t += row('Table II', ii + (scored && o.polygon_area_deg2 !== null ? '; area inside the scoring polygon '
         + num(o.polygon_area_deg2, 1, ' deg\u00b2') : ''));
    var iii = o.rank_iii !== null ? 'rank ' + o.rank_iii : 'not ranked';
    if (o.bj_area_deg2 !== null) {
      iii += '; ball-joint area ' + num(o.bj_area_deg2, 1, ' deg\u00b2') + ' at mounting angle \u03b3 = '
             + o.bj_gamma_deg + '\u00b0';
    } else if (scored) {
      iii += '; no one-piece ball-joint workspace at any mounting angle';
    }
    t += row('Table III', iii);
    var force;
    if (!PSR.force_column) force = 'not computed (study_forces.payload_force_stride is 0)';
    else if (o.payload_force_ratio === null) force = 'none (no scored grid point)';
    else force = num(o.payload_force_ratio, 3, '') + ' (largest static belt force per unit payload weight)';
    t += row('payload force ratio', force);
    var marks = PSR.paper.filter(function (p) { return p.index === k; });
    if (marks.length) {
      t += row('in the paper', marks.map(function (p) {
        return 'Table ' + p.table + ' rank ' + p.rank + ' (' + p.area_deg2 + ' deg\u00b2)'; }).join(', '));
    }
    if (o.outline_heights !== null) {
      t += row('outline', 'from a ' + o.outline_heights + ' \u00d7 ' + o.outline_heights + ' slider grid'
               + (o.outline_heights === PSR.study_heights ? ' (the study\u2019s)' : ' (the study\u2019s is '
               + PSR.study_heights + ' \u00d7 ' + PSR.study_heights + ')') + ', simplified to '
               + PSR.simplify_deg + '\u00b0');
    }
    return html + '<table>' + t + '</table>';
  }
  function title(o) { return 'the workspace of l = ' + o.l + ', d = ' + o.d + ' in the roll-pitch plane'; }
  function show(k) {
    if (typeof k !== 'number' || k < 0 || k >= PSR.designs.length) return;
    if (gd.getAttribute('data-selected') === String(k)) return;
    var o = PSR.designs[k];
    gd.setAttribute('data-selected', String(k));
    info.innerHTML = describe(k);
    // [null] for no outline: the trace keeps its legend entry, so the plot does not jump
    function line(v) { return v.length ? v : [null]; }
    Plotly.update(gd, {x: [line(o.ii.roll), line(o.bj.roll), [o.l]], y: [line(o.ii.pitch), line(o.bj.pitch), [o.d]]},
                  {'annotations[1].text': title(o)}, [T.outline_ii, T.outline_bj, T.selected]);
  }
  function pick(ev) {
    if (!ev || !ev.points || !ev.points.length) return;
    show(ev.points[0].customdata);
  }
  gd.on('plotly_hover', pick);
  gd.on('plotly_click', pick);
  gd.setAttribute('data-selected', String(PSR.initial));
  info.innerHTML = describe(PSR.initial);
  }
})();
"""


def explorer_html(data: dict) -> str:
    """The design explorer's page for :func:`psr.explorer.explorer_data`'s ``data``: one
    self-contained HTML file (plotly.js inlined: it works offline, with no server).

    The left panel is the (l, d) map of every design, coloured by its Table II or (a
    button) Table III score; the right panel the roll-pitch outline of the design under
    the pointer (or clicked), with the scoring polygon; below, its ranks, areas and
    force figure.
    """
    import json

    fig, traces, initial = explorer_figure(data)
    page_data = dict(data, traces=traces, initial=initial, div=EXPLORER_DIV, status=_EXPLORER_STATUS)
    payload = json.dumps(page_data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    plot = fig.to_html(full_html=False, include_plotlyjs=True, div_id=EXPLORER_DIV, post_script=_EXPLORER_SCRIPT,
                       config={"displaylogo": False, "responsive": True})
    study_n, outline_n = data["study_heights"], data["outline_heights"]
    if outline_n < study_n:
        grids = (f"Outlines come from a {outline_n} × {outline_n} slider grid (the study's is {study_n} × {study_n}), "
                 f"those of the ranked designs and the paper's from the study's grid; all are simplified to "
                 f"{data['simplify_deg']:g}°. Areas and ranks are the study's (reports/study.csv).")
    else:
        grids = (f"Outlines come from the study's {study_n} × {study_n} slider grid, simplified to "
                 f"{data['simplify_deg']:g}°. Areas and ranks are the study's (reports/study.csv).")
    return _EXPLORER_PAGE.format(data=payload, plot=plot, grids=grids)


def explorer_figure(data: dict):
    """The explorer's plotly figure for :func:`psr.explorer.explorer_data`'s ``data``,
    the index of each named trace in it (``{"table_ii": 0, ...}``: the page's script
    updates the outlines and the selection by these) and the index of the design shown
    first (Table II's rank 1, else the first one-piece design, else the first)."""
    from plotly.subplots import make_subplots

    designs = data["designs"]
    if not designs:
        raise ValueError("the explorer needs at least one design")
    initial = next((k for k, o in enumerate(designs) if o["rank_ii"] == 1),
                   next((k for k, o in enumerate(designs) if o["status"] == "one_piece"), 0))
    first = designs[initial]
    fig = make_subplots(rows=1, cols=2, column_widths=[0.5, 0.5], horizontal_spacing=0.14,
                        subplot_titles=("designs (hover over or click one)",
                                        f"the workspace of l = {first['l']:g}, d = {first['d']:g} "
                                        "in the roll-pitch plane"))
    traces = _Traces(fig)
    _add_designs(traces, designs)
    _add_marks(traces, data, first)
    _add_outlines(traces, data, first)
    _layout(fig, traces.views)
    return fig, traces.index, initial


class _Traces:
    """The figure's traces as they are added: each named trace's index, and the view
    that shows it ("II", "III": one table's buttons; "both")."""

    def __init__(self, fig):
        self.fig, self.index, self.views = fig, {}, []

    def add(self, name, trace, view, col):
        """Add ``trace`` to column ``col`` as ``name``, shown in ``view``; returns it as
        the figure holds it."""
        self.index[name] = len(self.views)
        self.views.append(view)
        self.fig.add_trace(trace, row=1, col=col)
        return self.fig.data[-1]


def _where(designs, test):
    return [k for k, o in enumerate(designs) if test(o)]


def _hover(label, score):
    return ("l = %{x} r, d = %{y} r<br>" + label + (": %{marker.color:.1f} deg²" if score else "")
            + "<extra></extra>")


def _designs_trace(designs, keys, name, **marker):
    import plotly.graph_objects as go

    return go.Scatter(x=[designs[k]["l"] for k in keys], y=[designs[k]["d"] for k in keys], mode="markers",
                      customdata=keys, name=name, marker=marker)


def _add_designs(traces, designs):
    """The map's designs: squares coloured by each table's score, the rest marked by status."""
    ok = _where(designs, lambda o: o.get("status") == "one_piece")
    scored_bj = [k for k in ok if designs[k]["bj_area_deg2"] is not None]
    colorbar = {"x": 0.43, "len": 0.85, "thickness": 12}
    # each hover text is set on the trace once added, as it always was (the page's JSON keeps its key order)
    traces.add("table_ii", _designs_trace(designs, ok, "Table II score", symbol="square", size=9, colorscale="Viridis",
                                          color=[designs[k]["polygon_area_deg2"] for k in ok],
                                          colorbar=dict(colorbar, title={"text": "Table II<br>deg²"})),
               "II", 1).hovertemplate = _hover("area inside the scoring polygon", True)
    traces.add("table_iii", _designs_trace(designs, scored_bj, "Table III score", symbol="square", size=9,
                                           colorscale="Viridis", color=[designs[k]["bj_area_deg2"] for k in scored_bj],
                                           colorbar=dict(colorbar, title={"text": "Table III<br>deg²"})),
               "III", 1).hovertemplate = _hover("ball-joint area, best γ", True)
    no_bj = [k for k in ok if designs[k]["bj_area_deg2"] is None]
    traces.add("no_ball_joint", _designs_trace(designs, no_bj, "no one-piece ball-joint workspace",
                                               symbol="square-open", size=8, color="#999"),
               "III", 1).hovertemplate = _hover("no one-piece ball-joint workspace", False)
    traces.add("disjoint", _designs_trace(designs, _where(designs, lambda o: o["status"] == "disjoint"),
                                          "disjoint (discarded)", symbol="x-thin", size=7,
                                          line={"width": 1.5, "color": "#777"}, color="#777"),
               "both", 1).hovertemplate = _hover("disjoint workspace: discarded", False)
    traces.add("no_workspace", _designs_trace(designs, _where(designs, lambda o: o["status"] in ("no_home_pose",
                                                                                             "no_workspace")),
                                              "no home pose / no workspace", symbol="circle", size=4, color="#bbb"),
               "both", 1).hovertemplate = _hover("no home pose or no workspace", False)


def _add_marks(traces, data, first):
    """On the map: the paper's designs, this study's ranks above them, the design shown."""
    import plotly.graph_objects as go

    designs = data["designs"]
    paper_size = 13
    for table, symbol in (("II", "circle-open"), ("III", "diamond-open")):
        marks = [p for p in data["paper"] if p["table"] == table]
        traces.add(f"paper_{table}", go.Scatter(
            x=[p["l"] for p in marks], y=[p["d"] for p in marks], mode="markers", name=f"paper's Table {table}",
            customdata=[-1 if p["index"] is None else p["index"] for p in marks],
            text=[f"paper's Table {table} rank {p['rank']}: {p['area_deg2']} deg²" for p in marks],
            hovertemplate="l = %{x} r, d = %{y} r<br>%{text}<extra></extra>",
            marker={"symbol": symbol, "size": paper_size, "color": "black", "line": {"width": 2}}), "both", 1)
    for table, column in (("II", "rank_ii"), ("III", "rank_iii")):
        # every eligible design has its ranks; the map labels the first ranking.top
        ranked = _where(designs, lambda o: o[column] is not None and o[column] <= data.get("top", o[column]))
        # above the paper's marks (a later trace), and off them: plotly sets text beside its
        # trace's marker, here an invisible one as large as the paper's; a white halo keeps
        # a label legible where it crosses a neighbour's square or mark
        traces.add(f"ranks_{table}", go.Scatter(
            x=[designs[k]["l"] for k in ranked], y=[designs[k]["d"] for k in ranked], mode="markers+text",
            text=[str(designs[k][column]) for k in ranked], textposition="top right",
            marker={"size": paper_size + 2, "opacity": 0, "color": "red"},
            textfont={"color": "red", "size": 13, "weight": "bold",
                      "shadow": "0 0 2px white, 0 0 2px white, 0 0 3px white"},
            name=f"this study's Table {table} ranks", hoverinfo="skip", showlegend=False), table, 1)
        # its legend entry, a red "Aa" as a text trace's (the invisible marker's would be a blot)
        traces.add(f"ranks_{table}_legend", go.Scatter(
            x=[None], y=[None], mode="text", text=[""], textfont={"color": "red", "size": 13, "weight": "bold"},
            name=f"this study's Table {table} ranks", hoverinfo="skip"), table, 1)
    traces.add("selected", go.Scatter(x=[first["l"]], y=[first["d"]], mode="markers", name="shown on the right",
                                      hoverinfo="skip", marker={"symbol": "circle-open", "size": 17, "color": "red",
                                                                "line": {"width": 3}}), "both", 1)


def _add_outlines(traces, data, first):
    """The right panel: the scoring polygon, the shown design's two outlines, the home pose."""
    import plotly.graph_objects as go

    polygon = np.asarray(data["polygon"], float)
    traces.add("polygon", go.Scatter(x=polygon[:, 0], y=polygon[:, 1], mode="lines", name="scoring polygon (Table II)",
                                     line={"dash": "dash", "color": "#555", "width": 1}, hoverinfo="skip"), "both", 2)

    def line(values):
        return values or [None]  # the JS's line(): an empty trace would lose its legend entry

    traces.add("outline_ii", go.Scatter(x=line(first["ii"]["roll"]), y=line(first["ii"]["pitch"]), mode="lines",
                                        name="workspace, Eqs. 14 and 16", line={"color": "#1f77b4", "width": 2},
                                        hovertemplate="roll %{x:.1f}°, pitch %{y:.1f}°<extra>Eqs. 14, 16</extra>"),
               "both", 2)
    limit = data["ball_joint_limit_deg"]
    traces.add("outline_bj", go.Scatter(x=line(first["bj"]["roll"]), y=line(first["bj"]["pitch"]), mode="lines",
                                        name=f"with the ball joints (≤ {limit:g}°) at the best γ",
                                        line={"color": "#ff7f0e", "width": 2},
                                        hovertemplate="roll %{x:.1f}°, pitch %{y:.1f}°<extra>ball joints</extra>"),
               "both", 2)
    traces.add("home", go.Scatter(x=[0], y=[0], mode="markers", name="home pose", hoverinfo="skip",
                                  marker={"symbol": "cross-thin", "size": 10, "line": {"width": 2, "color": "black"}}),
               "both", 2)


def _layout(fig, views):
    """Table II's view shown first, the buttons that switch tables, the axes."""
    def visible(table):
        return [v in ("both", table) for v in views]

    for k, v in enumerate(views):
        fig.data[k].visible = v in ("both", "II")
    fig.update_layout(
        height=620, hovermode="closest", margin={"t": 90, "l": 60, "r": 30, "b": 40}, plot_bgcolor="white",
        legend={"orientation": "h", "y": -0.12, "x": 0.5, "xanchor": "center", "font": {"size": 11}},
        updatemenus=[{"type": "buttons", "direction": "right", "x": 0.0, "xanchor": "left", "y": 1.16,
                      "yanchor": "top", "showactive": True, "buttons": [
                          {"label": "Table II: area inside the polygon", "method": "restyle",
                           "args": [{"visible": visible("II")}]},
                          {"label": "Table III: ball-joint area", "method": "restyle",
                           "args": [{"visible": visible("III")}]}]}])
    grid_style = {"showgrid": True, "gridcolor": "#eee", "zeroline": False, "linecolor": "#999", "mirror": True}
    fig.update_xaxes(title_text="arm length l (r)", row=1, col=1, **grid_style)
    fig.update_yaxes(title_text="platform edge d (r)", row=1, col=1, **grid_style)
    fig.update_xaxes(title_text="roll (deg)", row=1, col=2, **grid_style)
    fig.update_yaxes(title_text="pitch (deg)", row=1, col=2, scaleanchor="x2", scaleratio=1, **grid_style)


def write_explorer(path, data: dict, inputs=()) -> int:
    """Write the page (:func:`explorer_html` of ``data``) to ``path`` atomically
    (:func:`psr.files.atomic_write`, ``inputs`` the files it is made from); returns its
    size in bytes."""
    from ..files import atomic_write

    html = explorer_html(data).encode()
    atomic_write(path, html, inputs=inputs)
    return len(html)
