"""Edge adapters: the simulator's outputs to (and inputs from) the world outside the frame loop.

FlightGear visual (:mod:`.flightgear`), motion-platform datagram (:mod:`.rig_output`), both over
the non-blocking :mod:`.udp` sender; SDL2 joystick (:mod:`.joystick`, its pure axis arithmetic in
:mod:`.stick_axes`); Foxglove 3D scene (:mod:`.scene`, schemas in :mod:`.scene_schema`) and live
server (:mod:`.live`). Each takes plain numbers of a finished frame, never blocks the frame and
never raises on a missing peer; failures are counted. The feeds turn a run's record rows into
what each edge sends: :mod:`.visual_feed`, :mod:`.rig_feed`, :mod:`.live_feed` (with the viewer's
topics of :mod:`.view_topics`: the 3D scene and the cue errors of :mod:`.cue_rows`); the
joystick's per-frame state is the record of :mod:`.joystick_record`. :mod:`pilsim.runner.edges`
builds the enabled ones for a run. The joystick and the live server need the
optional extras ``joystick`` and ``live``; they import them only when used.
"""
