# Example programs users copy; each is also a ctest smoke test so it cannot rot.
