"""
An animated texture
===================

An animated texture is a texture with a fourth dimension, time: the frames of
an image (or a volume) at increasing times.
:class:`pvtexmap.textures.TextureSeries` holds them (a list of arrays, a
``(T, ...)`` array, or image files through
:func:`pvtexmap.imagedata.read_series`) and gives the texture at any time
within them, ``series.at(t)``: the two frames around ``t`` blended by the
time's distance to each (or, with ``method="nearest"``, the nearest frame). A
time outside the series is refused. :func:`pvtexmap.plotting.animate` writes
the animation (GIF, or MP4 with imageio-ffmpeg), a picture per time drawn per
pixel on the GPU, with a progress bar. An animated volume in world space, a
:class:`pvtexmap.volume.VolumeSeries`, is baked into a texture at any time.
"""

# %%
# Four key frames a second apart: waves drifting over a globe, as a simulation
# might write them out.
import os
import tempfile

import numpy as np
import pyvista as pv

from pvtexmap.imagedata import color_table
from pvtexmap.plotting import animate
from pvtexmap.textures import TextureSeries

height, width = 128, 256
v, u = np.mgrid[1:0:complex(0, height), 0:1:complex(0, width)]
viridis = color_table("viridis")
frames = []
for key in range(4):
    phase = 2 * np.pi * key / 4
    wave = np.sin(2 * np.pi * 6 * u + phase) * np.cos(np.pi * 3 * (v - 0.5) + phase / 2)
    frames.append(viridis[np.rint((wave + 1) / 2 * 255).astype(int)])
series = TextureSeries(frames, times=[0.0, 1.0, 2.0, 3.0])
print(series)

globe = pv.Sphere(theta_resolution=60, phi_resolution=30).texmap.spherical(up="z")

# %%
# Three seconds at ten pictures a second: 31 pictures, the 27 between the key
# frames blended from the two around them.
folder = tempfile.mkdtemp()
path = animate(globe, series, os.path.join(folder, "waves.gif"), times=np.linspace(0, 3, 31),
               fps=10, window_size=(320, 320), progress=False)
print(f"wrote {path.name}: {path.stat().st_size // 1024} kB")

# %%
# What some of the pictures show: a key frame, halfway to the next (the two
# blended), the next key frame, and the nearest frame at 1.4 s.
times = [0.0, 0.5, 1.0, 1.4]
pl = pv.Plotter(shape=(1, 4), window_size=(1200, 330))
for column, t in enumerate(times):
    pl.subplot(0, column)
    nearest = column == 3
    image = series.at(t, method="nearest" if nearest else None)
    pl.add_mesh(globe, texture=pv.Texture(image), smooth_shading=True)
    pl.add_text(f"t = {t} s" + (" (nearest)" if nearest else ""), font_size=10)
pl.link_views()
pl.show()

# %%
# An animated volume: a simulation's field written at three time steps (a warm
# blob rising through a box), each a ``pyvista.ImageData`` in the same place.
# A :class:`~pvtexmap.volume.VolumeSeries` holds them (frames that do not sit in
# one place are refused), and ``bake(source=series, time=t)`` paints the field
# at ``t`` into the ball's texture, per texel: at 0.5 the first two frames
# blended half and half (linear in time, as the series says; nothing moves
# between frames).
from pvtexmap.volume import VolumeSeries

steps = []
for step in range(3):
    grid = pv.ImageData(dimensions=(48, 48, 48), spacing=(2.4 / 47,) * 3, origin=(-1.2,) * 3)
    centre = np.array([0.0, -0.3, -0.7 + 0.7 * step])
    grid["temperature"] = np.exp(-3 * np.sum((grid.points - centre) ** 2, axis=1))
    steps.append(grid)
blob = VolumeSeries(steps, times=[0.0, 1.0, 2.0])
print(blob)

ball = pv.Sphere(radius=0.7, theta_resolution=40, phi_resolution=40).texmap.atlas()
pl = pv.Plotter(shape=(1, 4), window_size=(1200, 330))
for column, t in enumerate((0.0, 0.5, 1.0, 2.0)):
    images, _ = ball.texmap.bake(source=blob, time=t, size=256, cmap="inferno", clim=(0, 1))
    pl.subplot(0, column)
    pl.add_mesh(ball, texture=pv.Texture(images["temperature"]))
    pl.add_text(f"t = {t}", font_size=10)
    pl.view_xz()
pl.link_views()
pl.show()
