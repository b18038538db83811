"""Simulated IRC5 cell: the IRB-140 in PyBullet with F/T sensing and force control."""
