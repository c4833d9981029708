"""The hand, the object and the laws a trial obeys, as plain data and pure functions read from the
config alone: no engine client (docs/architecture.md, "Physics"). Both engines read it; so may the
analysis."""
