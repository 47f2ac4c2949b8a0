"""Tree of fragmentation: droplets tracked between successive snapshots by particle id
(paper sections 3 and 10, eq 10, Figs 4, 22, 23).

Between two successive droplet tables, mother ``a`` (earlier) and child ``b`` (later)
are linked when they share at least ``min_shared`` particle ids. A mother with
two or more children is a *breakup* event, a child with two or more mothers a
*coalescence* event. Events are dated at the later snapshot and placed at the
mass-weighted centroid of the droplets they produce (breakup: the children; coalescence:
the child). Generation: 0 for droplets without a mother; a child's generation is the
largest over its mothers of (mother's generation + 1 if that mother broke up, else
+0), so a droplet that only moves keeps its generation.

Breakup activity (eq 10): N_phi(r, z) = (number of breakup events in the crown cell)
/ (crown volume x observed time span), crown volume pi (r2^2 - r1^2) dz in 3D and
dr dz (per unit depth) in 2D; unit 1/(m^3 s).

Fragmentation spectrum (Fig 23): q = D_child / D_mother for every mother-child link of
a breakup (q < 1 normally) and of a coalescence (q > 1); PDF per unit q on
logarithmic bins, normalised by the total number of q samples, reported for all q
and apart for q < 1 (breakup) and q > 1 (coalescence). One-to-one links (the same
droplet seen twice) are not events and give no q.
"""

from __future__ import annotations

import json
import math
import time as _time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import sparse

from solver.io import atomic_path

from .common import Axis, h5_atomic, new_figure, savefig_atomic
from .droplets import DropletTable, droplet_tables, read_droplets


def link_tables(a: DropletTable, b: DropletTable, min_shared: int = 1) -> np.ndarray:
    """Mother-child links between tables ``a`` (earlier) and ``b``: array (E, 3) of
    (mother label, child label, shared particle count), sorted by (mother, child)."""
    ids_a, lab_a = a.id_labels()
    lab_b = np.repeat(b.label, np.diff(b.offsets))
    if len(ids_a) == 0 or len(b.ids) == 0:
        return np.zeros((0, 3), np.int64)
    pos = np.clip(np.searchsorted(ids_a, b.ids), 0, len(ids_a) - 1)
    hit = ids_a[pos] == b.ids
    m = sparse.coo_matrix((np.ones(int(hit.sum()), np.int64), (lab_a[pos[hit]], lab_b[hit])),
                          shape=(len(a), len(b))).tocsr()
    m.sum_duplicates()
    c = m.tocoo()
    keep = c.data >= min_shared
    e = np.stack([c.row[keep], c.col[keep], c.data[keep]], 1).astype(np.int64)
    return e[np.lexsort((e[:, 1], e[:, 0]))]


@dataclass
class Tree:
    """Nodes (droplet per snapshot), links, events and per-node generation."""

    node_step: list = field(default_factory=list)
    node_time: list = field(default_factory=list)
    node_label: list = field(default_factory=list)
    node_diameter: list = field(default_factory=list)
    node_centroid: list = field(default_factory=list)
    node_detached: list = field(default_factory=list)
    node_generation: list = field(default_factory=list)
    edges: list = field(default_factory=list)          # (node_a, node_b, shared, q)
    events: list = field(default_factory=list)         # dict(kind, time, step, x, mothers, children)
    q_breakup: list = field(default_factory=list)
    q_coalescence: list = field(default_factory=list)
    t_first: float = math.nan
    t_last: float = math.nan


def build_tree(tables, *, min_shared: int = 1) -> Tree:
    """Track droplets through an iterable of DropletTables (time order, two held at once)."""
    tr = Tree()
    prev, prev_nodes, prev_gen = None, None, None
    for tab in tables:
        base = len(tr.node_step)
        nodes = np.arange(base, base + len(tab))
        gen = np.zeros(len(tab), np.int64)
        if prev is None:
            tr.t_first = tab.time
        else:
            e = link_tables(prev, tab, min_shared)
            nchild = np.bincount(e[:, 0], minlength=len(prev)) if len(e) else np.zeros(len(prev), int)
            nmoth = np.bincount(e[:, 1], minlength=len(tab)) if len(e) else np.zeros(len(tab), int)
            for ma, ch, sh in e:
                g = prev_gen[ma] + (1 if nchild[ma] >= 2 else 0)
                gen[ch] = max(gen[ch], g)
                q = tab.diameter[ch] / prev.diameter[ma]
                tr.edges.append((int(prev_nodes[ma]), int(nodes[ch]), int(sh), float(q)))
                if nchild[ma] >= 2:
                    tr.q_breakup.append(q)
                if nmoth[ch] >= 2:
                    tr.q_coalescence.append(q)
            for ma in np.flatnonzero(nchild >= 2):
                ch = e[e[:, 0] == ma, 1]
                w = tab.mass[ch]
                x = (tab.centroid[ch] * w[:, None]).sum(0) / w.sum()
                tr.events.append(dict(kind="breakup", time=tab.time, step=tab.step, x=x.tolist(),
                                      mothers=[int(prev_nodes[ma])], children=[int(nodes[c]) for c in ch]))
            for ch in np.flatnonzero(nmoth >= 2):
                ma = e[e[:, 1] == ch, 0]
                tr.events.append(dict(kind="coalescence", time=tab.time, step=tab.step,
                                      x=tab.centroid[ch].tolist(),
                                      mothers=[int(prev_nodes[a]) for a in ma], children=[int(nodes[ch])]))
        tr.node_step += [tab.step] * len(tab)
        tr.node_time += [tab.time] * len(tab)
        tr.node_label += tab.label.tolist()
        tr.node_diameter += tab.diameter.tolist()
        tr.node_centroid += tab.centroid.tolist()
        tr.node_detached += tab.detached.tolist()
        tr.node_generation += gen.tolist()
        tr.t_last = tab.time
        prev, prev_nodes, prev_gen = tab, nodes, gen
    return tr


def activity_map(tree: Tree, r_edges, z_edges, *, dim: int = 3, axis: Axis = Axis()) -> np.ndarray:
    """Breakup activity N_phi on (r, z) crowns, eq 10 [1/(m^3 s)], shape (nr, nz)."""
    r_edges, z_edges = np.asarray(r_edges, float), np.asarray(z_edges, float)
    xs = np.array([ev["x"] for ev in tree.events if ev["kind"] == "breakup"]).reshape(-1, dim)
    if len(xs):
        r, z = axis.cylindrical(xs)
    else:
        r = z = np.zeros(0)
    counts, _, _ = np.histogram2d(r, z, bins=(r_edges, z_edges))
    dz = np.diff(z_edges)[None, :]
    if dim == 3:
        vol = math.pi * np.diff(r_edges**2)[:, None] * dz
    else:
        vol = np.diff(r_edges)[:, None] * dz
    span = tree.t_last - tree.t_first
    return counts / (vol * span) if span > 0 else counts * np.nan


def q_spectrum(tree: Tree, edges=None):
    """Fragmentation spectrum (Fig 23): ``edges`` (log bins of q), pdf of all q, of the
    breakup links (q < 1) and of the coalescence links (q > 1), each per unit q and
    normalised by the total number of q samples."""
    if edges is None:
        edges = np.logspace(-3, 1, 41)
    q = np.concatenate([np.asarray(tree.q_breakup, float), np.asarray(tree.q_coalescence, float)])
    n = max(len(q), 1)
    width = np.diff(edges)
    pdf = lambda s: np.histogram(s, edges)[0] / (n * width)
    return dict(edges=np.asarray(edges), pdf_all=pdf(q), pdf_breakup=pdf(q[q < 1]),
                pdf_coalescence=pdf(q[q > 1]), n_samples=len(q))


def write_graphml(tree: Tree, path) -> None:
    """The tree as GraphML (directed, mother -> child), node attributes time, step,
    label, diameter, generation, detached; edge attributes shared, q."""
    ns = "http://graphml.graphdrawing.org/xmlns"
    root = ET.Element("graphml", xmlns=ns)
    keys = [("time", "node", "double"), ("step", "node", "int"), ("label", "node", "int"),
            ("diameter", "node", "double"), ("generation", "node", "int"),
            ("detached", "node", "boolean"), ("shared", "edge", "int"), ("q", "edge", "double")]
    for name, dom, typ in keys:
        ET.SubElement(root, "key", {"id": name, "for": dom, "attr.name": name, "attr.type": typ})
    g = ET.SubElement(root, "graph", id="fragmentation", edgedefault="directed")
    for i in range(len(tree.node_step)):
        n = ET.SubElement(g, "node", id=f"n{i}")
        vals = dict(time=repr(float(tree.node_time[i])), step=str(tree.node_step[i]),
                    label=str(tree.node_label[i]), diameter=repr(float(tree.node_diameter[i])),
                    generation=str(tree.node_generation[i]),
                    detached="true" if tree.node_detached[i] else "false")
        for k, v in vals.items():
            ET.SubElement(n, "data", key=k).text = v
    for a, b, sh, q in tree.edges:
        e = ET.SubElement(g, "edge", source=f"n{a}", target=f"n{b}")
        ET.SubElement(e, "data", key="shared").text = str(sh)
        ET.SubElement(e, "data", key="q").text = repr(float(q))
    with atomic_path(path) as tmp:
        ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)


def write_tree(rundir, out, *, droplets: str | Path | None = None, r_edges=None, z_edges=None,
               q_edges=None, axis: Axis = Axis(), min_shared: int = 1, graphml=None, png=None,
               **droplet_kw) -> dict:
    """``airblast tree``: tree, events, activity map and q-spectrum into ``out`` (HDF5),
    the tree as GraphML (``graphml``, default ``out`` with suffix .graphml) and a PNG.
    Reads the droplet tables from ``droplets`` (an ``airblast droplets`` file) or
    computes them from ``rundir`` snapshot by snapshot."""
    t0 = _time.perf_counter()
    tables = read_droplets(droplets) if droplets else droplet_tables(rundir, **droplet_kw)
    tree = build_tree(tables, min_shared=min_shared)
    dim = len(tree.node_centroid[0]) if tree.node_centroid else 3
    if r_edges is None or z_edges is None:
        xs = np.array(tree.node_centroid).reshape(-1, dim)
        r, z = axis.cylindrical(xs) if len(xs) else (np.zeros(1), np.zeros(1))
        if r_edges is None:
            r_edges = np.linspace(min(0.0, r.min()), r.max() + 1e-12, 21)
        if z_edges is None:
            z_edges = np.linspace(z.min(), z.max() + 1e-12, 41)
    amap = activity_map(tree, r_edges, z_edges, dim=dim, axis=axis)
    spec = q_spectrum(tree, q_edges)
    ev = tree.events
    with h5_atomic(out) as h5:
        n = h5.create_group("nodes")
        n["step"], n["time"], n["label"] = tree.node_step, tree.node_time, tree.node_label
        n["diameter"] = tree.node_diameter
        n["centroid"] = np.array(tree.node_centroid).reshape(-1, dim)
        n["detached"], n["generation"] = tree.node_detached, tree.node_generation
        e = h5.create_group("edges")
        ed = np.array(tree.edges, float).reshape(-1, 4)
        e["mother"], e["child"] = ed[:, 0].astype(np.int64), ed[:, 1].astype(np.int64)
        e["shared"], e["q"] = ed[:, 2].astype(np.int64), ed[:, 3]
        g = h5.create_group("events")
        g["kind"] = np.array([0 if x["kind"] == "breakup" else 1 for x in ev], np.int8)
        g["kind"].attrs["meaning"] = "0 breakup, 1 coalescence"
        g["time"] = np.array([x["time"] for x in ev], float)
        g["step"] = np.array([x["step"] for x in ev], np.int64)
        g["x"] = np.array([x["x"] for x in ev], float).reshape(-1, dim)
        g["mothers"] = json.dumps([x["mothers"] for x in ev])
        g["children"] = json.dumps([x["children"] for x in ev])
        a = h5.create_group("activity")
        a["r_edges"], a["z_edges"], a["N_phi"] = r_edges, z_edges, amap
        a["N_phi"].attrs["unit"] = "1/(m^3 s)"
        s = h5.create_group("q_spectrum")
        for k, v in spec.items():
            s[k] = v
        h5.attrs.update(t_first=tree.t_first, t_last=tree.t_last, min_shared=min_shared)
    graphml = Path(graphml) if graphml else Path(out).with_suffix(".graphml")
    write_graphml(tree, graphml)
    if png is not None:
        fig, (ax1, ax2) = new_figure(1, 2, figsize=(10, 4))
        im = ax1.pcolormesh(np.asarray(z_edges) * 1e3, np.asarray(r_edges) * 1e3, amap, shading="flat")
        fig.colorbar(im, ax=ax1, label="N_phi [1/(m^3 s)]")
        ax1.set_xlabel("z [mm]"), ax1.set_ylabel("r [mm]"), ax1.set_title("breakup activity (eq 10)")
        c = np.sqrt(spec["edges"][1:] * spec["edges"][:-1])
        ax2.loglog(c, spec["pdf_breakup"], "o-", label="breakup q<1")
        ax2.loglog(c, spec["pdf_coalescence"], "s-", label="coalescence q>1")
        ax2.set_xlabel("q = D_child / D_mother"), ax2.set_ylabel("PDF"), ax2.legend()
        savefig_atomic(fig, png)
    nb = sum(1 for x in ev if x["kind"] == "breakup")
    return dict(n_nodes=len(tree.node_step), n_edges=len(tree.edges), n_breakup=nb,
                n_coalescence=len(ev) - nb, max_generation=max(tree.node_generation, default=0),
                graphml=str(graphml), wall_s=_time.perf_counter() - t0)
