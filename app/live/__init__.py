"""The live run: commands in, one thread that owns the physics, snapshots out.

- :mod:`.commands`, :mod:`.intent`: the typed commands a viewer's action becomes, and the
  one queue the callbacks put them in (merged and paced), with the run's levels;
- :mod:`.session`: the session thread (it applies the commands in order, steps the arm and
  its ghost in real time), with its parts :mod:`.run_changes` (a load, settings, the goal, a
  reset), :mod:`.tapes` (records the tape, plays tapes, with :mod:`.playback`'s player),
  :mod:`.scrubbing` (scrubs the history) and :mod:`.publishing` (publishes);
- :mod:`.arms`: an arm of the run (its simulator, link poses and trail; when it settled);
- :mod:`.snapshot`, :mod:`.probe`: the immutable picture it publishes, and what it reads of
  the law's last step for it (never evaluating the law again);
- :mod:`.history`, :mod:`.ring`, :mod:`.pacing`: checkpoints to scrub back to, bounded
  buffers, how many steps a tick owes real time;
- :mod:`.catalog`, :mod:`.kinematics`: which scenario runs (and its ghost), link poses and
  the reach.

It never imports viser: only the library (``gyrodemo``), NumPy and Pinocchio.
``tests/test_layers.py`` holds the line below.

App imports: none
"""
