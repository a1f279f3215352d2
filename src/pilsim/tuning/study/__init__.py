"""Study tuning: the ``[cueing]`` fitted to a study's scenarios (paper §4.2 and §5 outlook).

1. :mod:`.record`: each task (scenario and seed) runs once in closed loop; its aircraft motion
   is kept (it does not depend on the cueing unless the pilot feels the motion);
2. :mod:`.replay`: a candidate ``[cueing]`` is judged by running only cueing → platform →
   perception over the recorded motion, in the compiled kernels of ``pil run``;
3. :mod:`.score`: the objective (weighted perceived-cue errors, false and missing cues) and the
   constraints (envelope, interventions, tilt rate, beating no motion, the §4 masks);
4. :mod:`.search`: seeded differential evolution with a budget, a progress line and a journal
   that makes an interrupted search resumable, over :mod:`.pool` (processes or Dask);
5. :mod:`.session`: all of it for one tuning file, with the closed-loop check of the result;
   :mod:`.tables` and :mod:`.page` write what it found.
"""
