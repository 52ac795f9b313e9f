# A list at the top level.
- just
- a list
