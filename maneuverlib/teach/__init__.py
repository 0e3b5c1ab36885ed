"""Teaching aids: the self-checks students run after an exercise, and the instructors' explorers."""
