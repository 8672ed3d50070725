"""Creep-law kernels: each law's forces and spin moment from the creepages, and their dispatch by code."""
