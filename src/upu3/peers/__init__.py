"""Peer implementations of the 3-UPU in other engines (cross-checks, benchmarks).

Each module here imports its engine at import time; upu3's core never imports them.
"""
