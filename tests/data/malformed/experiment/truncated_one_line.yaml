# A tiny stepwise filling for tests: 2 mm beads in a D = 16 mm tube, 2 steps of
