#include "tool_run.h"
int main(void){return 0;}
