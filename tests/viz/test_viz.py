"""Pictures: scene renders, movie hook, the particle–neuron graph picture, plotting helpers."""
import numpy as np
import pytest

import pnd

pytest.importorskip("pyvista")
pytest.importorskip("matplotlib")
iio = pytest.importorskip("imageio.v3")

from pnd.viz import (Movie, VizError, bar_with_spread, draw_graph, have_ffmpeg, observed_order,  # noqa: E402
                     render_scene, training_curve, work_precision)


def not_blank(path, size=None):
    img = iio.imread(path)
    if size is not None:
        assert img.shape[1] == size[0] and img.shape[0] == size[1], img.shape
    assert img[..., :3].astype(float).var() > 0
    return img


def test_render_scene_sizes_fields_and_highlight(scene, tmp_path):
    sim = pnd.Simulation(scene, dt=1e-2, dT=2e-2)
    sim.run(2)
    a = not_blank(render_scene(sim, tmp_path / "speed.png", size=(320, 200)), (320, 200))
    b = not_blank(render_scene(scene, tmp_path / "gate.png", color_by="gate", show=("membrane",),
                               highlight="membrane.sensor", size=(300, 240)), (300, 240))
    not_blank(render_scene(scene, tmp_path / "set.png", color_by="set", show=("fluid", "dual"), size=(200, 160),
                           membrane="points"), (200, 160))
    # the highlight colour (magenta) is present only when asked for
    magenta = lambda im: np.any((im[..., 0] > 200) & (im[..., 1] < 60) & (im[..., 2] > 120))  # noqa: E731
    assert magenta(b) and not magenta(a)


def test_render_errors(scene, tmp_path):
    with pytest.raises(VizError, match="no positions"):
        render_scene(scene, tmp_path / "x.png", show=("h1",))
    with pytest.raises(VizError, match="unknown node set or kind 'fluidd'"):
        render_scene(scene, tmp_path / "x.png", show=("fluidd",))
    with pytest.raises(VizError, match="no shown set has that field"):
        render_scene(scene, tmp_path / "x.png", color_by="gate", show=("fluid",))
    g = pnd.Graph(2)
    g.add_nodes("h", pnd.Neuron, n=3)
    with pytest.raises(VizError, match="nothing to show"):
        render_scene(g, tmp_path / "x.png")
    g2 = pnd.Graph(2)
    g2.add_nodes("fluid", pnd.Fluid, n=0)
    with pytest.raises(VizError, match="nothing to show"):
        render_scene(g2, tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()


def test_movie_hook_writes_gif(tmp_path):
    from conftest import small_scene

    sim = pnd.Simulation(small_scene(2), dt=1e-2, dT=2e-2)
    m = Movie(tmp_path / "run.gif", every=2, size=(160, 120)).attach(sim)
    sim.run(4)
    assert not (tmp_path / "run.gif").exists()  # still a hidden temporary file
    path = m.close()
    frames = iio.imread(path, index=None)
    assert frames.shape[0] == 3 and frames.shape[1:3] == (120, 160)  # ticks 0, 2 and the final 4
    assert len(list(tmp_path.iterdir())) == 1
    if not have_ffmpeg():
        with pytest.raises(VizError, match="imageio-ffmpeg"):
            Movie(tmp_path / "run.mp4")
        assert Movie(tmp_path / "auto", format="auto").path.endswith(".gif")


def test_draw_graph_has_every_kind(scene, tmp_path):
    G = scene.to_networkx(per_entity=True)
    kinds = {d["kind"] for _, d in G.nodes(data=True)}
    assert kinds == {"fluid", "dual", "neuron"}
    img = not_blank(draw_graph(G, tmp_path / "graph.png", size=(8, 4), dpi=60), (480, 240))

    def has(hexcol):
        c = np.array([int(hexcol[i:i + 2], 16) for i in (1, 3, 5)])
        return np.any(np.all(np.abs(img[..., :3].astype(int) - c) < 12, axis=-1))

    from pnd.viz.graph import NODE_STYLE

    for k in ("fluid", "dual", "neuron"):
        assert has(NODE_STYLE[k][0]), k
    # a large scene is sampled
    from pnd.viz.graph import sampled_networkx

    S = sampled_networkx(scene, max_per_set=4, max_neurons=2)
    assert S.graph["sampled"]["fluid"][0] == 4 and S.number_of_nodes() == 4 + 4 + 2 + 2
    not_blank(draw_graph(scene, tmp_path / "g2.png", max_per_set=4, max_neurons=2, size=(6, 3), dpi=50))


def test_plots(tmp_path):
    rng = np.random.default_rng(0)
    ep = np.arange(60)
    csv = tmp_path / "log.csv"
    csv.write_text("episode,reward,epsilon\n" + "".join(f"{e},{np.sin(e / 9) + rng.normal(0, .1)},{max(.05, 1 - e / 40)}\n" for e in ep))
    not_blank(training_curve(csv, tmp_path / "train.png", window=5, size=(5, 3), dpi=60), (300, 180))
    not_blank(training_curve(rng.normal(size=30), tmp_path / "train2.png", size=(4, 3), dpi=50))
    rows = [dict(setting=s, dt=dt, error=c * dt ** p, wall=1 / dt) for s, p, c in (("a", 2, 1), ("b", 1, .1))
            for dt in (.1, .05, .025)]
    assert observed_order([.1, .05, .025], [1e-2, 2.5e-3, 6.25e-4]) == pytest.approx(2.0)
    not_blank(work_precision(rows, tmp_path / "wp.png", size=(4, 3), dpi=60), (240, 180))
    not_blank(bar_with_spread({"a": [1, 1.2, .9], "b": [.2, .3, .1]}, tmp_path / "bar.png", size=(4, 3), dpi=60))
    with pytest.raises(VizError, match="reward"):
        training_curve({"foo": [1, 2]}, tmp_path / "t3.png")
