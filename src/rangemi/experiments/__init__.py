"""The thesis's experiments (chapter 5) and a real robot's log (:mod:`.killian`): each
module computes and writes CSV/JSON; viz draws."""
