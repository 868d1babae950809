# track/: sources and tests of this concept.
