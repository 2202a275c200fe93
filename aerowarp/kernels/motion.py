"""Prescribed motion set on the device from the clock (so a captured step moves by itself)."""

import warp as wp

from .structs import f64

wp.set_module_options({"enable_backward": False})


@wp.kernel
def harmonic_motion_kernel(clock: wp.array(dtype=f64), amplitude: f64, reduced_frequency: f64,
                           tau0: f64, q: wp.array(dtype=f64), q_dot: wp.array(dtype=f64)):
    """q = A sin(k (tau - tau0)), q_dot = A k cos(k (tau - tau0)) for motion shape 0,
    tau = clock[0] (the level being solved for)."""
    t = clock[0] - tau0
    q[0] = amplitude * wp.sin(reduced_frequency * t)
    q_dot[0] = amplitude * reduced_frequency * wp.cos(reduced_frequency * t)
