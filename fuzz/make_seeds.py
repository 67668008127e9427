#!/usr/bin/env python3
"""Writes the fuzz seeds in fuzz/seeds/<target>/: small valid files, one per feature of each
format that its reader handles (byte orders, encodings, compression, vectors, grids, ...). Run
from anywhere, it rewrites the files in place with the same bytes. The EXR seeds come from
OpenImageIO's oiiotool (openimageio-tools), the others are written byte by byte here; the PDB
and PQR seeds are excerpts of data/1CA2.pdb and data/hca-bind_hca.pqr; the workspace seeds are
written by hand."""
import base64, gzip, os, struct, subprocess, zlib

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'seeds')
def w(target, name, data):
    d = os.path.join(root, target); os.makedirs(d, exist_ok=True)
    if isinstance(data, str): data = data.encode()
    open(os.path.join(d, name), 'wb').write(data)

NX, NY, NZ = 3, 2, 4
def vals(c=1):
    return [100*i + 10*j + k + 1000*cc for k in range(NZ) for j in range(NY) for i in range(NX) for cc in range(c)]

# ---- NRRD
geom = "space: left-posterior-superior\nspace directions: (0.5,0,0) (0.25,1,0) (0,0,2)\nspace origin: (1.5,-2,0.25)\n"
hdr = lambda t, enc, extra='': f"NRRD0004\n# fuzz seed\ntype: {t}\ndimension: 3\nsizes: {NX} {NY} {NZ}\n{geom}endian: little\nencoding: {enc}\n{extra}\n"
w('nrrd', 'raw_float.nrrd', hdr('float', 'raw').encode() + struct.pack('<%df' % (NX*NY*NZ), *vals()))
w('nrrd', 'text_uint8.nrrd', f"NRRD0004\ntype: uchar\ndimension: 3\nsizes: {NX} {NY} {NZ}\nspacings: 1 2 nan\nencoding: text\n\n" + ' '.join(str(v % 256) for v in vals()) + "\n")
w('nrrd', 'gzip_short.nrrd', hdr('short', 'gzip').encode() + gzip.compress(struct.pack('<%dh' % (NX*NY*NZ), *vals()), mtime=0))
w('nrrd', 'big_uint16.nrrd', hdr('uint16', 'raw').replace('endian: little', 'endian: big').encode() + struct.pack('>%dH' % (NX*NY*NZ), *vals()))
w('nrrd', 'vector_2d.nrrd', "NRRD0005\ntype: double\ndimension: 3\nsizes: 3 2 2\nkinds: 3-vector domain domain\nspacings: nan 0.5 2\nendian: little\nline skip: 1\nbyte skip: 2\nencoding: raw\n\nskipped line\nXX".encode() + struct.pack('<12d', *range(12)))
w('nrrd', 'skip_end.nrrd', "NRRD0004\ntype: int\ndimension: 2\nsizes: 2 3\nendian: little\nbyte skip: -1\nencoding: raw\n\n".encode() + struct.pack('<6i', 1, -2, 3, -4, 5, 6))

# ---- MetaImage (.mha, LOCAL data)
def mha(etype, fmt, data, extra='', msb=False):
    h = f"ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = {'True' if msb else 'False'}\n{extra}DimSize = {NX} {NY} {NZ}\nElementSpacing = 0.5 1 2\nOffset = 1 2 3\nElementType = {etype}\nElementDataFile = LOCAL\n"
    return h.encode() + data
w('metaimage', 'float_matrix.mha', mha('MET_FLOAT', None, struct.pack('<24f', *vals()), 'TransformMatrix = 0 1 0 -1 0 0 0 0 1\n'))
w('metaimage', 'short_msb.mha', mha('MET_SHORT', None, struct.pack('>24h', *vals()), msb=True))
w('metaimage', 'uchar_rgb.mha', mha('MET_UCHAR', None, bytes(v % 256 for v in vals(3)), 'ElementNumberOfChannels = 3\n'))
comp = zlib.compress(struct.pack('<24H', *vals()))
w('metaimage', 'compressed_ushort.mha', mha('MET_USHORT', None, comp, f'CompressedData = True\nCompressedDataSize = {len(comp)}\n'))
w('metaimage', 'ascii_double.mha', ("ObjectType = Image\nNDims = 2\nBinaryData = False\nDimSize = 3 2\nElementType = MET_DOUBLE\nElementDataFile = LOCAL\n" + ' '.join(str(v) for v in [0.5, 1, 2, 3, 4, 5]) + "\n").encode())

# ---- OpenDX
def dx(counts, deltas, rank='rank 0', items=None, values=None, name='3', follows='data follows'):
    n = counts[0]*counts[1]*counts[2]
    s = "# OpenDX fuzz seed\nobject 1 class gridpositions counts %d %d %d\norigin -1.5 0 2.25\n" % counts
    for d in deltas: s += "delta %s\n" % d
    s += "object 2 class gridconnections counts %d %d %d\n" % counts
    s += f"object {name} class array type double {rank} items {items or n} {follows}\n"
    vv = values or [0.5*i for i in range(n)]
    for i in range(0, len(vv), 3): s += ' '.join(str(v) for v in vv[i:i+3]) + "\n"
    s += 'attribute "dep" string "positions"\nobject "potential" class field\ncomponent "positions" value 1\ncomponent "connections" value 2\ncomponent "data" value %s\n' % name
    return s
w('opendx', 'scalar.dx', dx((3, 2, 2), ['0.5 0 0', '0 0.25 0', '0 0 1']))
w('opendx', 'oblique_nan.dx', dx((2, 2, 2), ['0.5 0.5 0', '-0.5 0.5 0', '0 0 1'], values=[1, 2, 'nan', 4, 'inf', -6, 7e-3, -8e2], follows='follows'))
w('opendx', 'vector.dx', dx((2, 2, 1), ['1 0 0', '0 1 0', '0 0 1'], rank='rank 1 shape 3', items=4, values=list(range(12)), name='"flow"'))

# ---- Gaussian cube
def cube(natoms, counts, vals_, orbitals=None):
    s = "fuzz seed cube\nsecond comment line\n"
    s += "%5d %12.6f %12.6f %12.6f\n" % (natoms, -1.0, 0.5, 2.0)
    axes = [(0.4, 0, 0), (0, 0.3, 0), (0.1, 0, 0.5)]
    for c, a in zip(counts, axes): s += "%5d %12.6f %12.6f %12.6f\n" % ((c,) + a)
    for i in range(abs(natoms)): s += "%5d %12.6f %12.6f %12.6f %12.6f\n" % (8 - 7*i, 0.0, 0.1*i, 0.2, 0.3)
    if orbitals: s += ' '.join(str(o) for o in [len(orbitals)] + orbitals) + "\n"
    for i in range(0, len(vals_), 6): s += ' '.join('%13.5E' % v for v in vals_[i:i+6]) + "\n"
    return s
w('cube', 'density.cube', cube(2, (2, 3, 2), [0.01*i for i in range(12)]))
w('cube', 'angstrom.cube', cube(1, (-2, -2, -2), [-0.5 + 0.1*i for i in range(8)]))
w('cube', 'orbitals.cube', cube(-2, (2, 2, 2), [0.001*i for i in range(16)], orbitals=[21, 22]))

# ---- PDB / PQR (small excerpts of the shipped files)
pdb = open(os.path.join(root, '..', '..', 'data', '1CA2.pdb')).read().splitlines(True)
def grab(pred, n): return [l for l in pdb if pred(l)][:n]
lines = grab(lambda l: l.startswith('HELIX'), 2) + grab(lambda l: l.startswith('SHEET'), 2) + grab(lambda l: l.startswith('CRYST1'), 1) + grab(lambda l: l.startswith('ATOM'), 22) + grab(lambda l: l.startswith('HETATM'), 2) + ['TER\n', 'END\n']
w('pdb', '1CA2_excerpt.pdb', ''.join(lines))
alt = ("MODEL        1\n"
       "ATOM      1  N  AALA A   1      11.104   6.134  -6.504  0.50  0.00           N  \r\n"
       "ATOM      2  N  BALA A   1      11.200   6.100  -6.500  0.50  0.00           N  \r\n"
       "ATOM      3  CA  ALA A   1      11.639   6.071  -5.147  1.00  0.00\r\n"
       "HETATM    4  O   HOH A   2       1.000   2.000   3.000  1.00  0.00           O  \r\n"
       "ATOM  *****  C   ALA A   1      10.0     5.0     -4.0  \r\n"
       "ENDMDL\nMODEL        2\n"
       "ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N  \n"
       "ENDMDL\n")
w('pdb', 'models_altloc.pdb', alt)
pqr = open(os.path.join(root, '..', '..', 'data', 'hca-bind_hca.pqr')).read().splitlines(True)
w('pdb', 'hca_excerpt.pqr', ''.join(pqr[:24]))
w('pdb', 'chain.pqr', "REMARK pqr\nATOM      1  N   GLY A   1      -1.000   2.000   3.000 -0.300 1.850\nATOM      2  CA  GLY A   1      0.0 2.0 3.0 0.1 1.9\nTER\nEND\n")

# ---- OBJ
w('obj', 'cube_normals.obj', """# cube
v 0 0 0 1 0 0
v 1 0 0 0 1 0
v 1 1 0 0 0 1
v 0 1 0 1 1 0
v 0 0 1 0 1 1
v 1 0 1 1 0 1
v 1 1 1 0.5 0.5 0.5
v 0 1 1 0 0 0
vn 0 0 -1
vn 0 0 1
vn 1 0 0
vt 0 0
vt 1 1
g box
usemtl red
f 1//1 4//1 3//1 2//1
f 5/1/2 6/2/2 7/1/2 8/2/2
f 2//3 3//3 7//3 6//3
f -8 -7 -3
l 1 2
p 3
""")
w('obj', 'triangles.obj', "o tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1/1 3/1 4/1\nf 2 3 4\ns off\n")

# ---- PLY
cube_v = [(0,0,0),(1,0,0),(1,1,0),(0,1,0),(0,0,1),(1,0,1),(1,1,1),(0,1,1)]
cube_f = [(0,3,2,1),(4,5,6,7),(0,1,5,4),(2,3,7,6),(1,2,6,5),(0,4,7,3)]
def ply_header(fmt, color=False, idx='int'):
    h = f"ply\nformat {fmt} 1.0\ncomment fuzz seed\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
    if color: h += "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    h += f"element face 6\nproperty list uchar {idx} vertex_indices\nend_header\n"
    return h
s = ply_header('ascii', True)
for i, v in enumerate(cube_v): s += "%g %g %g %d %d %d\n" % (v + (30*i, 255-30*i, 100))
for f in cube_f: s += "4 " + ' '.join(map(str, f)) + "\n"
w('ply', 'cube_ascii.ply', s)
b = ply_header('binary_little_endian').encode()
for v in cube_v: b += struct.pack('<3f', *v)
for f in cube_f: b += struct.pack('<B4i', 4, *f)
w('ply', 'cube_le.ply', b)
b = ply_header('binary_big_endian', idx='ushort').encode()
for v in cube_v: b += struct.pack('>3f', *v)
for f in cube_f: b += struct.pack('>B4H', 4, *f)
w('ply', 'cube_be.ply', b)
w('ply', 'extra_element.ply', "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uint8 int32 vertex_index\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n0 1\n")

# ---- legacy VTK volume
sp = "# vtk DataFile Version 3.0\nfuzz seed\n%s\nDATASET STRUCTURED_POINTS\nDIMENSIONS 3 2 2\nSPACING 0.5 1 2\nORIGIN 1 2 3\nPOINT_DATA 12\n"
w('vtk_volume', 'ascii_float.vtk', sp % 'ASCII' + "SCALARS density float 1\nLOOKUP_TABLE default\n" + ' '.join(str(0.5*i) for i in range(12)) + "\nVECTORS flow float\n" + ' '.join(str(i) for i in range(36)) + "\n")
w('vtk_volume', 'binary_uchar.vtk', (sp % 'BINARY' + "SCALARS mask unsigned_char 1\nLOOKUP_TABLE default\n").encode() + bytes(range(12)) + b"\nFIELD extra 1\nlabels 2 12 short\n" + struct.pack('>24h', *range(24)) + b"\n")
w('vtk_volume', 'aspect_double.vtk', "# vtk DataFile Version 2.0\nold header\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 1\nASPECT_RATIO 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 4\nSCALARS v double\nLOOKUP_TABLE default\n1 2 3 4\nCELL_DATA 1\nSCALARS c int\nLOOKUP_TABLE default\n7\n")
w('vtk_volume', 'binary_float_rgb.vtk', (sp % 'BINARY' + "SCALARS rgb float 3\nLOOKUP_TABLE default\n").encode() + struct.pack('>36f', *[0.1*i for i in range(36)]) + b"\n")

# ---- legacy VTK mesh
pd = "# vtk DataFile Version 3.0\nfuzz seed\nASCII\nDATASET POLYDATA\nPOINTS 5 float\n0 0 0 1 0 0 1 1 0 0 1 0 0.5 0.5 1\n"
w('vtk_mesh', 'polydata_ascii.vtk', pd + "POLYGONS 2 9\n4 0 1 2 3\n3 0 1 4\nTRIANGLE_STRIPS 1 5\n4 1 2 4 3\nLINES 1 3\n2 0 4\nVERTICES 1 2\n1 4\nPOINT_DATA 5\nNORMALS normals float\n0 0 1 0 0 1 0 0 1 0 0 1 0 0 1\nSCALARS temperature double 1\nLOOKUP_TABLE default\n1 2 3 4 5\nCOLOR_SCALARS rgb 3\n1 0 0 0 1 0 0 0 1 1 1 0 0 1 1\n")
bpd = b"# vtk DataFile Version 3.0\nfuzz seed\nBINARY\nDATASET POLYDATA\nPOINTS 4 float\n" + struct.pack('>12f', 0,0,0, 1,0,0, 0,1,0, 0,0,1) + b"\nPOLYGONS 2 8\n" + struct.pack('>8i', 3,0,1,2, 3,0,2,3) + b"\nPOINT_DATA 4\nSCALARS s unsigned_char 4\nLOOKUP_TABLE default\n" + bytes(range(16)) + b"\n"
w('vtk_mesh', 'polydata_binary.vtk', bpd)
w('vtk_mesh', 'unstructured.vtk', "# vtk DataFile Version 3.0\ntetra\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 5 double\n0 0 0 1 0 0 0 1 0 0 0 1 1 1 1\nCELLS 2 9\n4 0 1 2 3\n3 1 2 4\nCELL_TYPES 2\n10\n5\n")
w('vtk_mesh', 'structured_grid.vtk', "# vtk DataFile Version 3.0\nsgrid\nASCII\nDATASET STRUCTURED_GRID\nDIMENSIONS 2 2 2\nPOINTS 8 float\n0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 1 1 1\n")
w('vtk_mesh', 'rectilinear.vtk', "# vtk DataFile Version 3.0\nrgrid\nASCII\nDATASET RECTILINEAR_GRID\nDIMENSIONS 2 3 2\nX_COORDINATES 2 float\n0 1\nY_COORDINATES 3 float\n0 0.5 1\nZ_COORDINATES 2 float\n0 2\n")

# ---- VTK XML image data
def b64block(data):  # inline binary: UInt32 byte count, then data, encoded together
    return base64.b64encode(struct.pack('<I', len(data)) + data).decode()
vti_head = '<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt32"%s>\n  <ImageData WholeExtent="0 2 0 1 0 1" Origin="1 2 3" Spacing="0.5 1 2" Direction="0 1 0 -1 0 0 0 0 1">\n    <Piece Extent="0 2 0 1 0 1">\n      <PointData Scalars="density">\n'
vti_tail = '      </PointData>\n      <CellData>\n      </CellData>\n    </Piece>\n  </ImageData>\n%s</VTKFile>\n'
w('vti', 'ascii.vti', vti_head % '' + '        <DataArray type="Float32" Name="density" format="ascii">' + ' '.join(str(0.5*i) for i in range(12)) + '</DataArray>\n        <DataArray type="Int16" Name="labels" NumberOfComponents="2" format="ascii">' + ' '.join(str(i) for i in range(24)) + '</DataArray>\n' + vti_tail % '')
w('vti', 'binary.vti', vti_head % '' + '        <DataArray type="UInt8" Name="density" format="binary">' + b64block(bytes(range(12))) + '</DataArray>\n        <DataArray type="Float64" Name="flow" NumberOfComponents="3" format="binary">' + b64block(struct.pack('<36d', *range(36))) + '</DataArray>\n' + vti_tail % '')
raw = struct.pack('<I', 48) + struct.pack('<12f', *[0.25*i for i in range(12)])
w('vti', 'appended.vti', (vti_head % '' + '        <DataArray type="Float32" Name="density" format="appended" offset="0"/>\n' + vti_tail % '  <AppendedData encoding="raw">\n   _').encode().replace(b'</VTKFile>\n', b'') + raw + b'\n  </AppendedData>\n</VTKFile>\n')
data = struct.pack('<12H', *range(0, 1200, 100)); cz = zlib.compress(data)
zhead = struct.pack('<4I', 1, len(data), len(data), len(cz))
w('vti', 'zlib.vti', (vti_head % ' compressor="vtkZLibDataCompressor"' + '        <DataArray type="UInt16" Name="density" format="appended" offset="0"/>\n' + vti_tail % '  <AppendedData encoding="raw">\n   _').encode().replace(b'</VTKFile>\n', b'') + zhead + cz + b'\n  </AppendedData>\n</VTKFile>\n')

# ---- VTK XML polydata
pts = ' '.join(str(x) for v in [(0,0,0),(1,0,0),(1,1,0),(0,1,0),(0.5,0.5,1)] for x in v)
vtp = '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">\n  <PolyData>\n    <Piece NumberOfPoints="5" NumberOfVerts="0" NumberOfLines="1" NumberOfStrips="1" NumberOfPolys="2">\n      <PointData Normals="Normals" Scalars="rgb">\n        <DataArray type="Float32" Name="Normals" NumberOfComponents="3" format="ascii">0 0 1 0 0 1 0 0 1 0 0 1 0 0 1</DataArray>\n        <DataArray type="UInt8" Name="rgb" NumberOfComponents="3" format="ascii">255 0 0 0 255 0 0 0 255 9 9 9 200 100 50</DataArray>\n        <DataArray type="Float64" Name="pressure" format="ascii">1 2 3 4 5</DataArray>\n      </PointData>\n      <Points>\n        <DataArray type="Float32" NumberOfComponents="3" format="ascii">' + pts + '</DataArray>\n      </Points>\n      <Lines>\n        <DataArray type="Int64" Name="connectivity" format="ascii">0 4</DataArray>\n        <DataArray type="Int64" Name="offsets" format="ascii">2</DataArray>\n      </Lines>\n      <Strips>\n        <DataArray type="Int32" Name="connectivity" format="ascii">1 2 4 3</DataArray>\n        <DataArray type="Int32" Name="offsets" format="ascii">4</DataArray>\n      </Strips>\n      <Polys>\n        <DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3 0 1 4</DataArray>\n        <DataArray type="Int64" Name="offsets" format="ascii">4 7</DataArray>\n      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n'
w('vtp', 'ascii.vtp', vtp)
P = struct.pack('<12f', 0,0,0, 1,0,0, 0,1,0, 0,0,1)
C = struct.pack('<6q', 0,1,2, 0,2,3); O = struct.pack('<2q', 3, 6)
w('vtp', 'binary.vtp', '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32">\n  <PolyData>\n    <Piece NumberOfPoints="4" NumberOfPolys="2">\n      <PointData Scalars="s">\n        <DataArray type="Float32" Name="s" format="binary">' + b64block(struct.pack('<4f', 1, 2, 3, 4)) + '</DataArray>\n      </PointData>\n      <Points>\n        <DataArray type="Float32" NumberOfComponents="3" format="binary">' + b64block(P) + '</DataArray>\n      </Points>\n      <Polys>\n        <DataArray type="Int64" Name="connectivity" format="binary">' + b64block(C) + '</DataArray>\n        <DataArray type="Int64" Name="offsets" format="binary">' + b64block(O) + '</DataArray>\n      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n')
def zblock(d):
    c = zlib.compress(d); return struct.pack('<4I', 1, len(d), len(d), len(c)) + c
blocks = [zblock(P), zblock(C), zblock(O)]
offs = [0, len(blocks[0]), len(blocks[0]) + len(blocks[1])]
x = ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32" compressor="vtkZLibDataCompressor">\n  <PolyData>\n    <Piece NumberOfPoints="4" NumberOfPolys="2">\n      <Points>\n        <DataArray type="Float32" NumberOfComponents="3" format="appended" offset="%d"/>\n      </Points>\n      <Polys>\n        <DataArray type="Int64" Name="connectivity" format="appended" offset="%d"/>\n        <DataArray type="Int64" Name="offsets" format="appended" offset="%d"/>\n      </Polys>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding="raw">\n   _' % tuple(offs)).encode() + b''.join(blocks) + b'\n  </AppendedData>\n</VTKFile>\n'
w('vtp', 'zlib_appended.vtp', x)

# ---- VolVis SLC: magic, dimensions and bits, spacing, units/source/editing, compression, an
# icon (its size, then red, green and blue planes), then the slices, raw or run-length encoded
def slc(compression, slices, dims=(3, 2, 2), icon=(2, 1)):
    iw, ih = icon
    head = f"11111\n{dims[0]} {dims[1]} {dims[2]} 8\n0.5 0.25 2.0\n1 6 0\n{compression}\n{iw} {ih} X".encode()
    return head + bytes(range(3 * iw * ih)) + b''.join(slices)
def rle(values):  # literal runs of at most 127 bytes, then the end code
    out = b''
    for i in range(0, len(values), 127):
        part = bytes(values[i:i + 127]); out += bytes([0x80 | len(part)]) + part
    return out + b'\x00'
w('slc', 'raw.slc', slc(0, [bytes(range(6)), bytes(range(6, 12))]))
w('slc', 'rle_literal.slc', slc(1, [(lambda r: str(len(r)).encode() + b' X' + r)(rle(list(range(6 * k, 6 * k + 6)))) for k in range(2)]))
w('slc', 'rle_repeat.slc', slc(1, [b'3 X' + bytes([6, 40 + k, 0]) for k in range(2)]))
w('slc', 'no_icon.slc', slc(0, [bytes(6), bytes([255] * 6)], icon=(0, 0)))

# ---- STL: binary (80-byte header, count, then normal, three corners and attributes per
# triangle) and ASCII
def stl_binary(tris, header=b'fuzz seed'):
    out = header.ljust(80, b' ') + struct.pack('<I', len(tris))
    for t in tris: out += struct.pack('<12f', 0, 0, 1, *[c for p in t for c in p]) + b'\x00\x00'
    return out
square = [((0, 0, 0), (1, 0, 0), (1, 1, 0)), ((0, 0, 0), (1, 1, 0), (0, 1, 0))]
w('stl', 'square_binary.stl', stl_binary(square))
w('stl', 'solid_header_binary.stl', stl_binary(square, b'solid but binary'))
w('stl', 'square_ascii.stl', 'solid square\n' + ''.join('facet normal 0 0 1\n outer loop\n' + ''.join(f'  vertex {p[0]} {p[1]} {p[2]}\n' for p in t) + ' endloop\nendfacet\n' for t in square) + 'endsolid square\n')

# ---- PNG (written by hand: signature, IHDR, IDAT, IEND)
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
def png(w_, h_, depth, ctype, rows, extra=b''):
    raw_ = b''.join(b'\x00' + r for r in rows)
    return b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w_, h_, depth, ctype, 0, 0, 0)) + extra + chunk(b'IDAT', zlib.compress(raw_)) + chunk(b'IEND', b'')
w('png', 'rgba8.png', png(4, 3, 8, 6, [b''.join(bytes([x*60, y*80, 100, 255 - x*40]) for x in range(4)) for y in range(3)]))
w('png', 'grey16.png', png(2, 2, 16, 0, [struct.pack('>2H', 0, 65535), struct.pack('>2H', 1000, 30000)]))
w('png', 'grey_alpha.png', png(3, 1, 8, 4, [bytes([0, 255, 128, 128, 255, 0])]))
w('png', 'palette.png', png(2, 2, 8, 3, [bytes([0, 1]), bytes([1, 0])], chunk(b'PLTE', bytes([255, 0, 0, 0, 0, 255]))))
w('png', 'rgb_gamma.png', png(2, 1, 8, 2, [bytes([10, 20, 30, 200, 100, 0])], chunk(b'gAMA', struct.pack('>I', 100000))))

# ---- OpenEXR, through oiiotool; written only when missing, since oiiotool stamps the date in.
exr = os.path.join(root, 'exr')
os.makedirs(exr, exist_ok=True)
for args in (['--pattern', 'fill:top=0,0,0,1:bottom=1,1,1,0.5', '4x4', '4', '-d', 'half', '--compression', 'none', '-o', 'rgba_half.exr'],
             ['--pattern', 'constant:color=0.2,0.4,0.6,1,3', '3x2', '5', '--chnames', 'R,G,B,A,Z', '-d', 'float', '--compression', 'zip', '-o', 'rgbaz_float.exr'],
             ['--pattern', 'constant:color=0.5', '2x2', '1', '--chnames', 'Y', '-d', 'half', '--compression', 'rle', '-o', 'grey.exr'],
             ['--pattern', 'checker:width=2:height=2', '4x4', '3', '-d', 'half', '--tile', '4', '4', '--compression', 'piz', '-o', 'tiled_piz.exr']):
    if not os.path.exists(os.path.join(exr, args[-1])):
        subprocess.run(['oiiotool'] + args, cwd=exr, check=True)
