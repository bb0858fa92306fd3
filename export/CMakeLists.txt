# The export stage: built out by its own issue (see README.md).
