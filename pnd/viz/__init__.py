"""Pictures, movies and plots of pnd scenes.

Not imported by ``import pnd``; pyvista, matplotlib and imageio are imported
inside the functions that need them::

    from pnd.viz import render_scene, draw_graph, Movie
    render_scene(sim, "scene.png", color_by="gate")
    draw_graph(sim.graph, "graph.png")
"""
from pnd.viz.demo import demo_scene
from pnd.viz.graph import draw_graph, sampled_networkx
from pnd.viz.movie import Movie, have_ffmpeg
from pnd.viz.plots import bar_with_spread, moving_average, observed_order, training_curve, work_precision
from pnd.viz.scene import VizError, render_scene, scene_image

__all__ = ["render_scene", "scene_image", "Movie", "draw_graph", "sampled_networkx", "training_curve",
           "work_precision", "bar_with_spread", "moving_average", "observed_order", "demo_scene",
           "have_ffmpeg", "VizError"]
