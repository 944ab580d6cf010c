"""The thesis's chapter-5 experiments: compute, then save numbers for viz to draw."""
