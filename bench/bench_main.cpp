int contessaBenchMain() { return 0; } int main() { return contessaBenchMain(); }
