"""Watch it: the live page of ``render_mode="human"`` and the episode viewer.

- ``python -m hexapod_gym.view TASK [--policy FILE]`` runs one episode and plays it in
  the browser with its plots (:mod:`hexapod_gym.view.__main__` lists the options);
  ``--record FILE.npz`` keeps it, ``--episode FILE.npz`` plays a kept one.
- :mod:`hexapod_gym.view.episode`: the recorded episode and its file format.
- :mod:`hexapod_gym.view.live`: ``render_mode="human"``'s page.

Everything is served by Bokeh on 127.0.0.1 only, from a background thread; Bokeh
serves its own BokehJS from the installed package, so nothing is fetched from the
network. Needs the ``viewer`` extra: ``pip install 'hexapod_gym[viewer]'``.
"""
