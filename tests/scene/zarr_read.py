# Reads arrays of a Zarr v2 store with zarr-python (Debian's python3-zarr
# 2.13): writes each array's voxels, C order, little endian, to its OUT file
# and prints one JSON line {arrays: [{shape, dtype}...], attributes: <the
# group's attributes>}. Run it with /usr/bin/python3 (Debian's modules).
# Usage: zarr_read.py STORE ARRAY OUT [ARRAY OUT ...]
import json
import sys

import numpy as np
import zarr

store, pairs = sys.argv[1], sys.argv[2:]
group = zarr.open_group(store, mode="r")
arrays = []
for name, out in zip(pairs[0::2], pairs[1::2]):
    a = group[name]
    data = np.ascontiguousarray(a[:])
    data.astype(data.dtype.newbyteorder("<")).tofile(out)
    arrays.append({"shape": list(a.shape), "dtype": str(a.dtype)})
print(json.dumps({"arrays": arrays, "attributes": group.attrs.asdict()}))
