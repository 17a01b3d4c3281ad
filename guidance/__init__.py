"""Guidance of Ou et al. 2023: the EKF, the improved T-MPSP and the laws built on them.

Pure numerics: no file I/O, no printing, no JSBSim. The compiled kernels are in
:mod:`guidance.core`.
"""
