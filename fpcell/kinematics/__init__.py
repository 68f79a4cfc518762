"""Kinematics: array chains with batched FK and Jacobians, analytic IK (OPW 6R, planar 2R),
multi-turn branches, positioner FK and singularity measures. Arrays in, arrays out (m, rad)."""
