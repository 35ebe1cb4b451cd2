"""Ready-made scenes built from pnd's public API.

``pnd.scenes.peristalsis``: the flagship, a periodic flexible tube of
particle-neuron duals filled with SPH fluid that learns peristalsis
(Alexiadis et al. 2020).  Importing this package imports nothing heavy.
"""
