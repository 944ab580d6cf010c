"""The thesis's experiments (chapter 5): each module computes and writes CSV/JSON; viz draws."""
