# Unit tests of calib
