// placeholder so the module library has a translation unit until its code lands
