"""Course tooling: the student edition, the M3 report and the synthetic trial records.

These need nbformat, nbclient and nbconvert (the ``course`` extra); the physics does not.
"""
