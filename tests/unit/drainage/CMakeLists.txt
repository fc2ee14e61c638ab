# Unit tests of core/drainage
