# eval/: sources and tests of this concept.
