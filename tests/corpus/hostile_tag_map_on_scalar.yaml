# Issue 12: the one-line file '!!map xy'. Property: a located error, no crash.
!!map xy
