# The bake stage: built out by its own issue (see README.md).
