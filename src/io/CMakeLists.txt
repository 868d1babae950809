# io/: sources and tests of this concept.
