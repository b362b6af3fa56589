# Independent estimate of the extreme dihedral angles of tets with K <= 5:
# pattern search over the rotations U, V and sigma_2 of A = U diag(1, s2, 0.2) V^T
# applied to a regular tet. Run: python3 tests/data/dihedral_extremes.py
# Output (2026-12-12): min 16.098933951056782 / max 148.4136619034721, both at s2 = 1.
import math, random
def mat(a,b):
    return [[sum(a[i][k]*b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
def rot(ax):
    th=math.sqrt(sum(x*x for x in ax))
    if th<1e-15: return [[1,0,0],[0,1,0],[0,0,1]]
    k=[x/th for x in ax]; c=math.cos(th); s=math.sin(th); C=1-c
    x,y,z=k
    return [[c+x*x*C, x*y*C-z*s, x*z*C+y*s],[y*x*C+z*s, c+y*y*C, y*z*C-x*s],[z*x*C-y*s, z*y*C+x*s, c+z*z*C]]
s3=math.sqrt(3)
R=[[1,0.5,0.5],[0,s3/2,s3/6],[0,0,math.sqrt(2/3)]]
def dihedrals(P):
    pts=[[0,0,0]]+[[P[0][j],P[1][j],P[2][j]] for j in range(3)]
    faces=[[1,2,3],[0,3,2],[0,1,3],[0,2,1]]
    def sub(a,b): return [a[i]-b[i] for i in range(3)]
    def cr(u,v): return [u[1]*v[2]-u[2]*v[1],u[2]*v[0]-u[0]*v[2],u[0]*v[1]-u[1]*v[0]]
    n=[cr(sub(pts[f[1]],pts[f[0]]),sub(pts[f[2]],pts[f[0]])) for f in faces]
    out=[]
    for k,l in [(2,3),(1,3),(1,2),(0,3),(0,2),(0,1)]:
        a,b=n[k],n[l]
        c=cr(a,b); sn=math.sqrt(sum(x*x for x in c)); cs=-sum(a[i]*b[i] for i in range(3))
        out.append(math.degrees(math.atan2(sn,cs)))
    return out
def f(p, which):
    u=rot(p[0:3]); v=rot(p[3:6]); s2=0.2+0.8/(1+math.exp(-p[6]))
    S=[[1,0,0],[0,s2,0],[0,0,0.2]]
    vt=[[v[j][i] for j in range(3)] for i in range(3)]
    A=mat(mat(u,S),vt); P=mat(A,R)
    d=dihedrals(P)
    return min(d) if which=='min' else -max(d)
random.seed(1)
for which in ['min','max']:
    best=1e9;bp=None
    for start in range(40):
        p=[random.uniform(-3,3) for _ in range(7)]
        val=f(p,which); step=0.5
        while step>1e-9:
            improved=False
            for i in range(7):
                for sgn in (1,-1):
                    q=p[:]; q[i]+=sgn*step
                    vq=f(q,which)
                    if vq<val: p,val=q,vq; improved=True
            if not improved: step/=2
        if val<best: best,bp=val,p
    print(which, best if which=='min' else -best, 0.2+0.8/(1+math.exp(-bp[6])))
