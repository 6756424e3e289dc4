"""Pure-numpy tools of thesis chapter 3 (polynomials, pole placement, ACA, quaternions,
pseudoinverses) and input validation helpers."""
