"""The foundations every stage may import: rotation conversions (`rotations`), the one 22-joint
skeleton and its forward kinematics (`skeleton`, offsets in the package root's skeleton.json), and
the 3-point condition, canonical window frame and targets (`features`). They import nothing else
of the package."""
