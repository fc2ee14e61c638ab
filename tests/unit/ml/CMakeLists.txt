# Unit tests of ml
