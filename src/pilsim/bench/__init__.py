"""``pil bench``: the speed figures of issue 14, each next to its target.

* :mod:`.bare` — the yardstick: a bare JSBSim loop of the scenario's aircraft, rate and frames;
* :mod:`.processes` — whole processes timed side by side: ``pil run`` against the bare loop,
  a long run against a short one, the start-up of the command line;
* :mod:`.stages` — microseconds per frame of each stage of a run, measured in this process;
* :mod:`.report` — real time, batch, and the report that puts it all together.

The package imports nothing when loaded, so that ``python -m pilsim.bench.bare`` stays bare.
"""
