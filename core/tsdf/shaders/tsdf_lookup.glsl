// The block index of a key (VKL_TSDF_EMPTY: not allocated), by linear probing of `slots`, which
// the including shader declares (readonly HashSlot slots[]).
uint lookupBlock(uint key, uint mask) {
  if (key == VKL_TSDF_EMPTY) return VKL_TSDF_EMPTY;
  uint s = slotOfKey(key, mask);
  for (uint probe = 0u; probe <= mask; ++probe) {
    uint k = slots[s].key;
    if (k == key) return slots[s].block;
    if (k == VKL_TSDF_EMPTY) return VKL_TSDF_EMPTY;
    s = (s + 1u) & mask;
  }
  return VKL_TSDF_EMPTY;
}
