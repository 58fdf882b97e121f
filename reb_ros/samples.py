"""
SampleBlock: the one data structure that the node, the bag writer and the analysis consume.

All arrays are float64, SI units, frame ``bearing`` (z along the shaft, y up).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SampleBlock:
    """
    A block of consecutive output samples of the simulator.

    Attributes
    ----------
    t0 : float
        Simulation time of the first sample (s).
    sample_rate : float
        Samples per second (Hz); sample k is at ``t0 + k / sample_rate``.
    acceleration : ndarray (n, 3)
        Linear acceleration of the sensor body (m/s^2), bearing frame.
    angular_velocity : ndarray (n, 3)
        Angular velocity of the sensor body (rad/s), bearing frame.
    shaft_speed : ndarray (n,)
        Angular speed of the rotating (inner) ring about z (rad/s).
    cage_speed : ndarray (n,)
        Angular speed of the cage about z (rad/s).
    ring_position : ndarray (n, 3)
        Inner-ring centre relative to the outer-ring centre (m).
    ring_tilt : ndarray (n, 4)
        Quaternion (w, x, y, z) of the inner ring relative to the outer ring with the spin
        about z removed: the tilt of the ring.
    load_inner, load_outer : ndarray (n, z)
        Normal contact load of each ball on the inner / outer race (N).
    drive_torque : ndarray (n,)
        Torque the drive applies to keep the imposed speed (N m): the friction torque.
    fidelity : str
        Which model produced the block (``full`` for the multi-body model).
    """

    t0: float
    sample_rate: float
    acceleration: np.ndarray
    angular_velocity: np.ndarray
    shaft_speed: np.ndarray
    cage_speed: np.ndarray
    ring_position: np.ndarray
    ring_tilt: np.ndarray
    load_inner: np.ndarray
    load_outer: np.ndarray
    drive_torque: np.ndarray
    fidelity: str = 'full'

    @property
    def n(self) -> int:
        """Number of samples in the block."""
        return int(self.acceleration.shape[0])

    @property
    def times(self) -> np.ndarray:
        """Sample times (s), exactly ``t0 + k / sample_rate``."""
        return self.t0 + np.arange(self.n) / self.sample_rate
