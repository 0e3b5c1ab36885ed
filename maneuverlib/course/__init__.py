"""Course tooling: the student edition, the M3 report, the website, the Lab workspace.

These need nbformat, nbclient and nbconvert (the ``course`` extra); the physics does not.
"""
