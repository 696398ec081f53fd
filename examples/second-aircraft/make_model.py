"""Writes model.npz: the linear model of a second aircraft, as a user would export it from
python-control or SciPy (a 2-state pitch-rate / angle-of-attack rate model with 3 SJA arrays,
and its reference model).  Run with Debian's python3 (numpy):

    python3 examples/second-aircraft/make_model.py examples/second-aircraft/model.npz

The numbers are illustrative, not a real aircraft's.
"""
import sys

import numpy as np

A = np.array([[-4.0, 0.5],
              [0.3, -6.0]])
# Three arrays: the first two act mostly on the first state, the third on the second.
B = np.array([[0.9, 0.7, 0.1],
              [0.1, 0.2, 0.8]])
A_m = np.array([[-5.0, 0.0],
                [0.0, -7.0]])
B_m = np.array([1.0, 0.5])
np.savez(sys.argv[1] if len(sys.argv) > 1 else "model.npz", A=A, B=B, A_m=A_m, B_m=B_m)
