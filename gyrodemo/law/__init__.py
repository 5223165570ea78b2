"""The control law and its compiled step: what the thesis's controller computes, and fast.

- :mod:`.control`: the :class:`~gyrodemo.law.control.Controller` (transpose-Jacobian APE,
  damping injection, the gyroscopic steering force), with :mod:`.control_gains` (a
  scenario's law settings as the controller's numbers) and :mod:`.control_goal` (the goal
  and the desired path placed);
- :mod:`.control_step`: what one control step computed (``gd.ControlStep``);
- :mod:`.kernels`, :mod:`.task_law`, :mod:`.fused`: the law's compiled terms (Numba), the
  buffers they exchange declared in :mod:`.layout`;
- :mod:`.compose`, :mod:`.step_template`, :mod:`.kernel_prep`: one compiled step module per
  (path, orientation mode, APE shape) in use, written from the template and compiled ahead;
- :mod:`.kernel_mode`, :mod:`.interpreted`, :mod:`.numba_cache`: compiled or interpreted,
  and the on-disk cache kept fresh;
- :mod:`.diagnostics`: energies, powers and the step's forces read back for display and tests.

The law reads the settings, the paths, orientation modes, APE shapes and gain schedules;
the simulator and the studies read it.
"""
