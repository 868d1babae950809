# fit/: sources and tests of this concept.
