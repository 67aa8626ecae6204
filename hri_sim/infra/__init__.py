"""Infrastructure every room of hri_sim uses: errors, atomic files and output folders,
what a command says on stderr, how processes stop, the one entry point for randomness,
figure files.

- ``errors``: the library's errors for bad input (one line each) and ``first_line``.
- ``atomic``: files written under a temporary name and renamed when whole.
- ``outputs``: output folders (manifest, staging and atomic exchange, one run at a time).
- ``progress``: progress bars and the lines a command says on stderr; stdout kept for
  the result.
- ``lifecycle``: SIGTERM as Ctrl-C, workers that die with their parent, streams that
  cannot be closed.
- ``randomness``: a seed or Generator, converted once; independent streams.
- ``figure_files``: a figure written as PNG and SVG, atomically.
- ``process_tree``: the processes below a process, from /proc (to stop what a run
  started by PID).

May import: ``controllers`` and nothing else of hri_sim (it is the bottom layer).
"""
