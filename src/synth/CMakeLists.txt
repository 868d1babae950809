# synth/: sources and tests of this concept.
