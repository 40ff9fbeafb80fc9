#!/usr/bin/env python3
# Fits the polynomial of simd::atan2_upper (src/core/simd.hpp) with mpmath (python3-mpmath): prints,
# per degree, the worst relative error of atan on [0, tan(pi/8)] and, for degrees 9 and 10, the
# coefficients as C hex floats (lowest power first).
# Method: Chebyshev interpolation of g(z) = (atan(sqrt z)/sqrt z - 1) / z on [0, tan(pi/8)^2], so that
# atan(u) = u + u z g(z), z = u^2. Prints coefficients (monomial, in z) and the max relative error of atan.
import mpmath as mp
mp.mp.dps = 50
b = mp.tan(mp.pi/8)**2
def g(z):
    if z == 0: return mp.mpf(-1)/3
    s = mp.sqrt(z)
    return (mp.atan(s)/s - 1)/z
for n in range(6, 12):
    nodes = [b/2*(1+mp.cos(mp.pi*(k+0.5)/(n+1))) for k in range(n+1)]
    # solve Vandermonde for monomial coefficients
    A = mp.matrix([[x**j for j in range(n+1)] for x in nodes])
    y = mp.matrix([g(x) for x in nodes])
    c = mp.lu_solve(A, y)
    cf = [float(c[j]) for j in range(n+1)]
    worst = 0
    for i in range(2001):
        u = mp.tan(mp.pi/8)*i/2000
        if u == 0: continue
        z = u*u
        p = mp.mpf(0)
        for j in reversed(range(n+1)): p = p*z + mp.mpf(cf[j])
        a = u + u*z*p
        worst = max(worst, abs(a/mp.atan(u)-1))
    print(n, float(worst))
    if n == 9 or n==10: print([float.hex(v) for v in cf])
